// `cathnav-cli characterize`: the chapter-4 bench experiments from tracker readings.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "cli/cli_runner.hpp"

using ::testing::HasSubstr;

namespace {

/// The mean of one figure ("position_error_mm" or "d4_error_mm", which follows it) of one
/// experiment and band from the --json output.
double figureMean(const std::string& json, const std::string& experiment, const std::string& band,
                  const std::string& figure) {
  const std::string before = figure == "d4_error_mm" ? "\"position_error_mm\":\\{[^}]*\\}," : "";
  const std::regex re("\"experiment\":\"" + experiment + "\",\"band_mmHg\":\"" + band + "\"[^{]*" + before +
                      "\"" + figure + "\":\\{\"mean\":(-?[0-9.eE+-]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return NAN;
  return std::stod(m[1]);
}
double positionError(const std::string& json, const std::string& experiment, const std::string& band) {
  return figureMean(json, experiment, band, "position_error_mm");
}
double d4Error(const std::string& json, const std::string& experiment, const std::string& band) {
  return figureMean(json, experiment, band, "d4_error_mm");
}

// Every tree runs these checks: the sanitizer trees build the layers at -O1, where the command
// takes about 1 s and prints the same figures as the release tree (checked under ASan).
// Two reps keep the test fast; the averaged readings then still carry ≈ 0.1 mm of noise per
// coordinate, which adds to the 0.2 mm plant error of the lowest band.
TEST(CliCharacterize, TwistSweepAtLowestPressureIsNearTable42) {
  const auto r = runCli("characterize --reps 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const double low = positionError(r.out, "twist", "0-10");
  // Table 4.2: 0.25 ± 0.11 mm at 0–10 mmHg.
  EXPECT_NEAR(low, 0.25, 0.15) << r.out;
  // The error rises with the pressure band, as in table 4.2 (0.74 and 2.23 mm).
  EXPECT_GT(positionError(r.out, "twist", "10-20"), low);
  EXPECT_GT(positionError(r.out, "twist", "20-30"), 1.2);
}

// The chord (d4) error of the twist sweep in table 4.2 rises with the pressure: 0.22 ± 0.13,
// 0.67 ± 0.33, 2.1 ± 1.46 mm. A bench catheter longer than the nominal 50 mm lengthens the chord
// while the pressure shortens it, so the two cancel in some band (50.2 mm gave 0.08 / 0.34 / 1.28);
// slightly shorter, they add.
TEST(CliCharacterize, TwistSweepChordErrorRisesWithPressureAsInTable42) {
  const auto r = runCli("characterize --reps 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const double low = d4Error(r.out, "twist", "0-10");
  const double mid = d4Error(r.out, "twist", "10-20");
  const double high = d4Error(r.out, "twist", "20-30");
  EXPECT_NEAR(low, 0.22, 0.13) << r.out;
  EXPECT_NEAR(mid, 0.67, 0.33) << r.out;
  EXPECT_NEAR(high, 2.1, 1.46) << r.out;
  EXPECT_LT(low, mid);
  EXPECT_LT(mid, high);
}

TEST(CliCharacterize, TextOutputHasEveryTableAndTheLineFits) {
  const auto r = runCli("characterize --reps 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* t : {"Table 4.1", "Table 4.2", "Table 4.3", "Table 4.4", "Table 4.5", "Table 4.6", "Table 4.7",
                        "Table 4.8", "Table 4.9", "Section 4.2"})
    EXPECT_THAT(r.out, HasSubstr(t));
  for (const char* band : {"0-10 mmHg", "10-20 mmHg", "20-30 mmHg"}) EXPECT_THAT(r.out, HasSubstr(band));
  EXPECT_THAT(r.out, HasSubstr("dead zone"));
}

TEST(CliCharacterize, KnobDeadZoneFromTheReadingsIsAboutTenDegrees) {
  const auto r = runCli("characterize --reps 2 --json");
  ASSERT_EQ(r.exit_code, 0);
  const std::regex re("\"name\":\"deflection\",\"dead_zone_deg\":(-?[0-9.eE+-]+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, re)) << r.out;
  EXPECT_NEAR(std::stod(m[1]), 10.0, 2.5);  // §4.2: θ0 ≅ 10°
}

TEST(CliCharacterize, BadRepsIsAUsageError) {
  EXPECT_EQ(runCli("characterize --reps 0").exit_code, 2);
  EXPECT_EQ(runCli("characterize --plant /nonexistent/plant.toml").exit_code, 2);
}

}  // namespace
