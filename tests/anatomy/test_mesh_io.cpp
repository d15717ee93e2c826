// Loading STL/OBJ/PLY files written by hand in the test, writing and reading back, and the
// errors for files that cannot be used.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/anatomy/triangle_mesh.hpp"
#include "shapes.hpp"

namespace cathnav::anatomy {
namespace {

namespace fs = std::filesystem;

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() /
           ("cathnav-mesh-io-" + std::to_string(::getpid()) + "-" + test);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& file) const { return (dir_ / file).string(); }
  std::string write(const std::string& file, const std::string& content) const {
    std::ofstream out(path(file), std::ios::binary);
    out << content;
    return path(file);
  }

  fs::path dir_;
};

// The tetrahedron (0,0,0), (2,0,0), (0,3,0), (0,0,4), faces wound outward.
const std::vector<Eigen::Vector3d> kTetra = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0, 4}};
const std::vector<std::array<int, 3>> kTetraFaces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
constexpr double kTetraVolume = 2.0 * 3.0 * 4.0 / 6.0;

// Every expected vertex appears exactly once among the loaded ones (order is the reader's).
void expectSameVertexSet(const std::vector<Eigen::Vector3d>& loaded,
                         const std::vector<Eigen::Vector3d>& expected, double tolerance) {
  ASSERT_EQ(loaded.size(), expected.size());
  for (const auto& e : expected) {
    int matches = 0;
    for (const auto& v : loaded) matches += (v - e).norm() <= tolerance ? 1 : 0;
    EXPECT_EQ(matches, 1) << "vertex " << e.transpose();
  }
}

void appendLe32(std::string& bytes, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((value >> (8 * i)) & 0xFFU));
}
void appendFloat(std::string& bytes, float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  appendLe32(bytes, bits);
}

TEST_F(MeshIo, AsciiStlTetrahedron) {
  std::string stl = "solid tetra\n";
  for (const auto& f : kTetraFaces) {
    stl += " facet normal 0 0 0\n  outer loop\n";
    for (const int i : f) {
      stl += "   vertex " + std::to_string(kTetra[i].x()) + " " + std::to_string(kTetra[i].y()) +
             " " + std::to_string(kTetra[i].z()) + "\n";
    }
    stl += "  endloop\n endfacet\n";
  }
  stl += "endsolid tetra\n";
  const TriangleMesh mesh = loadMesh(write("tetra.stl", stl));
  EXPECT_EQ(mesh.name, "tetra");
  EXPECT_EQ(mesh.faces.size(), 4U);
  expectSameVertexSet(mesh.vertices, kTetra, 0.0);  // small integers are exact in float
  EXPECT_TRUE(isClosed(mesh));
  EXPECT_NEAR(enclosedVolume(mesh), kTetraVolume, 1e-12);
}

TEST_F(MeshIo, BinaryStlTetrahedron) {
  std::string bytes(80, '\0');
  bytes.replace(0, 14, "binary tetra  ");  // a header not starting with "solid"
  appendLe32(bytes, static_cast<std::uint32_t>(kTetraFaces.size()));
  for (const auto& f : kTetraFaces) {
    for (int k = 0; k < 3; ++k) appendFloat(bytes, 0.0F);  // normal, recomputed by readers
    for (const int i : f) {
      for (int k = 0; k < 3; ++k) appendFloat(bytes, static_cast<float>(kTetra[i][k]));
    }
    bytes.append(2, '\0');  // attribute byte count
  }
  ASSERT_EQ(bytes.size(), 84U + 50U * kTetraFaces.size());
  const TriangleMesh mesh = loadMesh(write("Tetra_Binary.STL", bytes));  // extension in capitals
  EXPECT_EQ(mesh.name, "Tetra_Binary");
  EXPECT_EQ(mesh.faces.size(), 4U);
  expectSameVertexSet(mesh.vertices, kTetra, 0.0);
  EXPECT_TRUE(isClosed(mesh));
  EXPECT_NEAR(enclosedVolume(mesh), kTetraVolume, 1e-12);
}

TEST_F(MeshIo, ObjQuadIsTriangulatedAndObjectsMerged) {
  // A 2 × 3 quad in z = 0 and, as a second object, a right triangle with legs 4 and 5 at z = 1.
  const std::string obj =
      "# two objects\n"
      "o quad\n"
      "v 0 0 0\nv 2 0 0\nv 2 3 0\nv 0 3 0\n"
      "f 1 2 3 4\n"
      "o triangle\n"
      "v 0 0 1\nv 4 0 1\nv 0 5 1\n"
      "f 5 6 7\n";
  const TriangleMesh mesh = loadMesh(write("patch.obj", obj));
  EXPECT_EQ(mesh.name, "patch");
  EXPECT_EQ(mesh.faces.size(), 3U);
  expectSameVertexSet(mesh.vertices,
                      {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}, {0, 0, 1}, {4, 0, 1}, {0, 5, 1}},
                      0.0);
  EXPECT_NEAR(surfaceArea(mesh), 2.0 * 3.0 + 0.5 * 4.0 * 5.0, 1e-12);
  EXPECT_FALSE(isClosed(mesh));
}

// Unit cube scaled by 2 and moved by (1, 2, 3): corner i has bits (x, y, z) = (i&1, i&2, i&4);
// quads counter-clockwise from outside.
const std::vector<std::array<int, 4>> kCubeQuads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
std::vector<Eigen::Vector3d> cubeCorners() {
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 8; ++i) {
    c.emplace_back(1.0 + 2.0 * (i & 1), 2.0 + 2.0 * ((i >> 1) & 1), 3.0 + 2.0 * ((i >> 2) & 1));
  }
  return c;
}

TEST_F(MeshIo, AsciiPlyCube) {
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : cubeCorners()) {
    ply += std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  }
  for (const auto& q : kCubeQuads) {
    ply += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
           " " + std::to_string(q[3]) + "\n";
  }
  const TriangleMesh mesh = loadMesh(write("cube.ply", ply));
  EXPECT_EQ(mesh.faces.size(), 12U);
  expectSameVertexSet(mesh.vertices, cubeCorners(), 0.0);
  ASSERT_TRUE(isClosed(mesh));
  // Positive: the reader kept the outward winding through triangulation.
  EXPECT_NEAR(enclosedVolume(mesh), 8.0, 1e-12);
}

TEST_F(MeshIo, BinaryLittleEndianPlyCube) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\n"
      "property float y\nproperty float z\nelement face 6\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (const auto& v : cubeCorners()) {
    for (int k = 0; k < 3; ++k) appendFloat(ply, static_cast<float>(v[k]));
  }
  for (const auto& q : kCubeQuads) {
    ply.push_back(static_cast<char>(4));
    for (const int i : q) appendLe32(ply, static_cast<std::uint32_t>(i));
  }
  const TriangleMesh mesh = loadMesh(write("cube_binary.ply", ply));
  EXPECT_EQ(mesh.name, "cube_binary");
  EXPECT_EQ(mesh.faces.size(), 12U);
  expectSameVertexSet(mesh.vertices, cubeCorners(), 0.0);
  ASSERT_TRUE(isClosed(mesh));
  EXPECT_NEAR(enclosedVolume(mesh), 8.0, 1e-12);
}

void expectRoundTrip(const TriangleMesh& original, const TriangleMesh& loaded) {
  EXPECT_EQ(loaded.faces.size(), original.faces.size());
  // Single precision in the reader: within 1e-6 mm for coordinates of magnitude ≤ 20 mm.
  expectSameVertexSet(loaded.vertices, original.vertices, 1e-5);
  ASSERT_TRUE(isClosed(loaded));
  EXPECT_NEAR(enclosedVolume(loaded), enclosedVolume(original), 1e-5 * enclosedVolume(original));
}

TEST_F(MeshIo, SaveThenLoadStlAndPly) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  T.pretranslate(Eigen::Vector3d(1.25, -3.5, 7.0));
  TriangleMesh sphere = transformed(test_shapes::icosphere(12.0, 2), T);
  sphere.name = "left atrium";  // a space, which the STL solid name replaces
  saveMeshAsciiStl(sphere, path("atrium.stl"));
  saveMeshPly(sphere, path("atrium.ply"));
  const TriangleMesh from_stl = loadMesh(path("atrium.stl"));
  const TriangleMesh from_ply = loadMesh(path("atrium.ply"));
  EXPECT_EQ(from_stl.name, "atrium");
  expectRoundTrip(sphere, from_stl);
  expectRoundTrip(sphere, from_ply);
  // The PLY text itself carries the doubles exactly (17 significant digits).
  std::ifstream in(path("atrium.ply"));
  std::string line;
  while (std::getline(in, line) && line != "end_header") {
  }
  double x = 0.0, y = 0.0, z = 0.0;
  in >> x >> y >> z;
  EXPECT_EQ(x, sphere.vertices[0].x());
  EXPECT_EQ(y, sphere.vertices[0].y());
  EXPECT_EQ(z, sphere.vertices[0].z());
}

void expectMeshError(const std::string& file, const std::string& fragment) {
  try {
    loadMesh(file);
    FAIL() << file << " loaded";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST_F(MeshIo, ErrorsNameTheFileAndTheProblem) {
  expectMeshError(path("absent.stl"), "absent.stl");
  expectMeshError(path("absent.stl"), "does not exist");
  expectMeshError(write("points.xyz", "0 0 0\n"), ".stl");  // lists what is supported
  expectMeshError(write("points.xyz", "0 0 0\n"), "'.xyz'");
  expectMeshError(write("empty.stl", ""), "empty.stl");
  expectMeshError(write("garbage.stl", "this is not a mesh at all\n\x01\x02\x03"), "garbage.stl");
  expectMeshError(write("nothing.stl", "solid nothing\nendsolid nothing\n"), "nothing.stl");
  // Only line primitives: assimp reads it, but there is no surface.
  expectMeshError(write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"),
                  "contains no triangles");
  expectMeshError(write("garbage.ply", "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n"),
                  "garbage.ply");
}

TEST_F(MeshIo, WritersRejectInvalidMeshes) {
  TriangleMesh bad = test_shapes::box({1, 1, 1}, {0, 0, 0});
  bad.faces[0][0] = 99;
  EXPECT_THROW(saveMeshAsciiStl(bad, path("bad.stl")), MeshError);
  EXPECT_THROW(saveMeshPly(bad, path("bad.ply")), MeshError);
  EXPECT_THROW(saveMeshPly(test_shapes::box({1, 1, 1}, {0, 0, 0}),
                           path("no/such/directory/box.ply")),
               MeshError);
}

}  // namespace
}  // namespace cathnav::anatomy
