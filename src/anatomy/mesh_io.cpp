#include "cathnav/anatomy/mesh_io.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <locale>
#include <map>

namespace cathnav::anatomy {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSupported = ".stl (ASCII or binary), .obj, .ply (ASCII or binary)";

std::string lowerCase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::ofstream openForWriting(const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw MeshError("cannot open '" + path + "' for writing");
  out.imbue(std::locale::classic());
  return out;
}

void finishWriting(std::ofstream& out, const std::string& path) {
  out.flush();
  if (!out) throw MeshError("writing '" + path + "' failed");
}

}  // namespace

TriangleMesh loadMesh(const std::string& path) {
  const fs::path file(path);
  const std::string extension = lowerCase(file.extension().string());
  if (extension != ".stl" && extension != ".obj" && extension != ".ply") {
    throw MeshError("mesh file '" + path + "': unsupported extension '" +
                    file.extension().string() + "'; supported are " + kSupported);
  }
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw MeshError("mesh file '" + path + "' does not exist or is not a regular file");
  }

  Assimp::Importer importer;
  // PreTransformVertices bakes node transforms into the vertices, so every mesh of the scene is
  // in the file's one coordinate frame and can be merged.
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  if (scene == nullptr) {
    throw MeshError("mesh file '" + path + "' could not be read: " + importer.GetErrorString());
  }

  TriangleMesh mesh;
  mesh.name = file.stem().string();
  // Assimp joins vertices only when all their attributes agree; STL facet normals keep the
  // corners of neighbouring facets apart. Joining on the position alone restores the shared
  // vertices (exact equality only: no two distinct points of the file are merged).
  std::map<std::array<double, 3>, std::uint32_t> index_of_position;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    if (part == nullptr || part->mVertices == nullptr) continue;
    std::vector<std::uint32_t> joined(part->mNumVertices);
    for (unsigned v = 0; v < part->mNumVertices; ++v) {
      const aiVector3D& q = part->mVertices[v];
      const std::array<double, 3> key{static_cast<double>(q.x), static_cast<double>(q.y),
                                      static_cast<double>(q.z)};
      const auto [it, inserted] =
          index_of_position.try_emplace(key, static_cast<std::uint32_t>(mesh.vertices.size()));
      if (inserted) mesh.vertices.emplace_back(key[0], key[1], key[2]);
      joined[v] = it->second;
    }
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by Triangulate
      std::array<std::uint32_t, 3> tri{};
      bool in_range = true;
      for (int k = 0; k < 3; ++k) {
        const unsigned idx = face.mIndices[k];
        in_range = in_range && idx < part->mNumVertices;
        tri[k] = in_range ? joined[idx] : 0;
      }
      if (!in_range) {
        throw MeshError("mesh file '" + path + "': a face refers to a vertex it does not have");
      }
      mesh.faces.push_back(tri);
    }
  }
  if (mesh.faces.empty()) throw MeshError("mesh file '" + path + "' contains no triangles");
  try {
    validate(mesh);
  } catch (const MeshError& e) {
    throw MeshError("mesh file '" + path + "': " + e.what());
  }
  return mesh;
}

void saveMeshAsciiStl(const TriangleMesh& mesh, const std::string& path) {
  validate(mesh);
  std::ofstream out = openForWriting(path);
  // The STL grammar has one word after "solid"; spaces in a name would end it early.
  std::string solid = mesh.name.empty() ? std::string("mesh") : mesh.name;
  std::replace_if(solid.begin(), solid.end(), [](unsigned char c) { return std::isspace(c); }, '_');
  out.precision(9);
  out << "solid " << solid << '\n';
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3d n = faceNormal(mesh, f);
    out << "  facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n    outer loop\n";
    for (const std::uint32_t i : mesh.faces[f]) {
      const Eigen::Vector3d& v = mesh.vertices[i];
      out << "      vertex " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << solid << '\n';
  finishWriting(out, path);
}

void saveMeshPly(const TriangleMesh& mesh, const std::string& path) {
  validate(mesh);
  std::ofstream out = openForWriting(path);
  out << "ply\nformat ascii 1.0\ncomment CathNav anatomy mesh, millimetres\n"
      << "element vertex " << mesh.vertices.size() << '\n'
      << "property double x\nproperty double y\nproperty double z\n"
      << "element face " << mesh.faces.size() << '\n'
      << "property list uchar int vertex_indices\nend_header\n";
  out.precision(17);
  for (const auto& v : mesh.vertices) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& f : mesh.faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  finishWriting(out, path);
}

}  // namespace cathnav::anatomy
