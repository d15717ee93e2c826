#pragma once
// Reading anatomy surface meshes from files and writing them back.
//
// Units: coordinates are taken as millimetres, as they are stored. 3D Slicer exports
// segmentations in millimetres (in its RAS or LPS frame, as chosen in the export dialog), which is
// the frame a landmark registration then maps to the tracker. No scaling is applied.
//
// Precision: files are read through assimp, which holds coordinates in single precision
// (ai_real is float in Debian's build), so a loaded coordinate is within about 6e-8 of its value
// relative to its magnitude — far below any segmentation's resolution.
#include <string>

#include "cathnav/anatomy/triangle_mesh.hpp"

namespace cathnav::anatomy {

/// Loads a triangle mesh from .stl (ASCII or binary), .obj or .ply (ASCII or binary); the
/// extension is matched without regard to case. Polygons are triangulated, node transforms of the
/// file's scene are applied, all meshes of the scene are merged into one, and vertices at exactly
/// the same position are joined (STL stores each facet's corners separately; shared vertices
/// are what makes isClosed() and the pseudo-normals of MeshIndex work). Point and line
/// primitives are ignored. The name is the file's stem. The result passes validate().
/// Throws MeshError naming the file for: a missing file, an unsupported extension, an error
/// reported by assimp (its message included), or a file without triangles.
TriangleMesh loadMesh(const std::string& path);

/// Writes an ASCII STL ("solid <name>", one facet per face with its unit normal), with 9
/// significant digits — enough to reproduce every single-precision value a reader stores.
/// Throws MeshError if the mesh fails validate() or the file cannot be written.
void saveMeshAsciiStl(const TriangleMesh& mesh, const std::string& path);

/// Writes an ASCII PLY (format ascii 1.0; double x, y, z; uchar/int vertex index lists) with 17
/// significant digits, so a double-precision reader gets the vertices back exactly (loadMesh
/// gets them to single precision, see above). Throws
/// MeshError if the mesh fails validate() or the file cannot be written.
void saveMeshPly(const TriangleMesh& mesh, const std::string& path);

}  // namespace cathnav::anatomy
