// `cathnav-cli chamber-mesh`: the simulated chamber as a mesh file the console can load, with
// the landmarks in the mesh frame.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/anatomy/triangle_mesh.hpp"
#include "cli/cli_runner.hpp"

using ::testing::HasSubstr;

namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("cathnav-cli-" + std::to_string(::getpid()) + "-" + name)).string();
}

TEST(CliChamberMesh, WritesTheDefaultChamberAsAClosedMeshWithItsLandmarksOnTheSurface) {
  const std::string path = tempPath("chamber.ply");
  const auto r = runCli("chamber-mesh --out " + path + " --rings 40 --segments 80");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const cathnav::anatomy::TriangleMesh mesh = cathnav::anatomy::loadMesh(path);
  std::filesystem::remove(path);
  EXPECT_TRUE(cathnav::anatomy::isClosed(mesh));
  // config/plant/default.toml: semi_axes_mm = [22.5, 20.0, 17.5]; loadMesh reads single precision.
  const Eigen::Vector3d abc(22.5, 20.0, 17.5);
  for (const auto& v : mesh.vertices) ASSERT_NEAR(v.cwiseQuotient(abc).squaredNorm(), 1.0, 1e-5);
  // Each landmark line: name and three coordinates; each point lies on the faceted wall.
  const std::regex landmark_line(R"(  (\w+) +(-?[0-9.]+) +(-?[0-9.]+) +(-?[0-9.]+))");
  const cathnav::anatomy::MeshIndex index(mesh);
  int landmarks = 0;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, landmark_line)) continue;
    const Eigen::Vector3d p(std::stod(m[2]), std::stod(m[3]), std::stod(m[4]));
    EXPECT_LT(std::abs(index.signedDistance(p)), 0.1) << m[1];
    ++landmarks;
  }
  EXPECT_EQ(landmarks, 3) << r.out;
  EXPECT_THAT(r.out, HasSubstr("tricuspid_annulus"));
}

TEST(CliChamberMesh, RefusesAnOutputFormatTheConsoleCannotReadAndAMissingOut) {
  EXPECT_EQ(runCli("chamber-mesh --out " + tempPath("chamber.obj")).exit_code, 2);
  EXPECT_EQ(runCli("chamber-mesh").exit_code, 2);
  EXPECT_EQ(runCli("chamber-mesh --out " + tempPath("c.stl") + " --rings 1").exit_code, 2);
}

}  // namespace
