// Plant files: both shipped files load, and every kind of mistake is a load error naming the key.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cathnav/config/toml_reader.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "sim/plant_test_support.hpp"

namespace cathnav::sim {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The default plant file with the first line starting with `key = ` replaced by `replacement`.
std::string defaultWith(const std::string& key, const std::string& replacement) {
  const std::string text = readText(testing::plantFile("default.toml"));
  const std::string needle = "\n" + key + " = ";
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "key not found: " << key;
  if (at == std::string::npos) return text;
  const std::size_t end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + replacement + text.substr(end);
}

std::string loadError(const std::string& text) {
  try {
    config::TomlReader r = config::TomlReader::fromString(text, "plant.toml");
    plantParamsFromToml(r);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PlantFiles, BothShippedFilesLoad) {
  const PlantParams vivo = testing::defaultPlantParams();
  EXPECT_EQ(vivo.name, "swine-ra");
  EXPECT_DOUBLE_EQ(vivo.catheter.bending_length_mm, 51.5);  // true L differs from nominal 50
  EXPECT_DOUBLE_EQ(vivo.catheter.tip_length_mm, 5.3);
  EXPECT_DOUBLE_EQ(vivo.knob.dead_zone_deg, 10.0);
  EXPECT_EQ(vivo.reference_landmark, "high_ra");
  const PlantParams bench = testing::benchPlantParams();
  EXPECT_EQ(bench.name, "bench-phantom");
  EXPECT_DOUBLE_EQ(bench.heart.chamber_amplitude_mm, 0.0);
  EXPECT_DOUBLE_EQ(bench.breathing.amplitude_mm, 0.0);
  EXPECT_NEAR(bench.pressure.hydrostatic_mmHg_per_mm, 1.0 / 13.0, 1e-3);  // §4.3.1
}

TEST(PlantFiles, UnmodifiedTextLoads) { EXPECT_EQ(loadError(readText(testing::plantFile("default.toml"))), ""); }

TEST(PlantFiles, MissingKeyIsAnError) {
  const std::string e = loadError(defaultWith("k2", ""));
  EXPECT_NE(e.find("twist.k2"), std::string::npos) << e;
}

TEST(PlantFiles, UnknownKeyIsAnError) {
  const std::string e = loadError(defaultWith("k2", "k2 = 0.75\nk2_typo = 0.5"));
  EXPECT_NE(e.find("k2_typo"), std::string::npos) << e;
}

TEST(PlantFiles, WrongTypeIsAnError) {
  const std::string e = loadError(defaultWith("dead_zone_deg", "dead_zone_deg = \"ten\""));
  EXPECT_NE(e.find("knob.dead_zone_deg"), std::string::npos) << e;
}

TEST(PlantFiles, OutOfRangeIsAnError) {
  EXPECT_NE(loadError(defaultWith("k1", "k1 = 1.2")).find("translation.k1"), std::string::npos);
  EXPECT_NE(loadError(defaultWith("precision_mm", "precision_mm = -0.4")).find("tracker.precision_mm"),
            std::string::npos);
  EXPECT_NE(loadError(defaultWith("semi_axes_mm", "semi_axes_mm = [22.5, 20.0]")).find("chamber.semi_axes_mm"),
            std::string::npos);
}

TEST(PlantFiles, InconsistentValuesAreErrors) {
  // Unwinding may not turn the shaft faster than the handle (§3.7): k2/(1 − w) ≤ 1.
  EXPECT_NE(loadError(defaultWith("windup_per_deg", "windup_per_deg = 0.3")).find("twist.windup_per_deg"),
            std::string::npos);
  EXPECT_NE(loadError(defaultWith("axis_z", "axis_z = [0.0, 0.0, -2.0]")).find("base.axis_x"), std::string::npos);
  EXPECT_NE(loadError(defaultWith("direction", "direction = [0.0, 0.0, 0.0]")).find("breathing.direction"),
            std::string::npos);
  EXPECT_NE(loadError(defaultWith("reference", "reference = \"coronary_sinus\"")).find("landmarks.reference"),
            std::string::npos);
  EXPECT_NE(loadError(defaultWith("schema_version", "schema_version = 2")).find("schema_version"), std::string::npos);
  // Each term alone is in range, together they would bend the section backwards near its ends.
  std::string uneven = defaultWith("curvature_mid_excess", "curvature_mid_excess = 0.45");
  const std::size_t at = uneven.find("\ncurvature_distal_gradient = ");
  ASSERT_NE(at, std::string::npos);
  uneven = uneven.substr(0, at + 1) + "curvature_distal_gradient = 0.2" + uneven.substr(uneven.find('\n', at + 1));
  EXPECT_NE(loadError(uneven).find("catheter.curvature_mid_excess"), std::string::npos);
  EXPECT_EQ(loadError(defaultWith("curvature_distal_gradient", "curvature_distal_gradient = 0.1")), "");
}

TEST(PlantFiles, MissingFileIsAnError) {
  EXPECT_THROW(loadPlantParams(testing::plantFile("no-such-plant.toml")), config::ConfigError);
}

}  // namespace
}  // namespace cathnav::sim
