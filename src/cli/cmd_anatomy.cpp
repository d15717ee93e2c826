// `chamber-mesh`: the simulated plant's right-atrium wall as an anatomy mesh file, with the
// landmarks in the mesh's frame, so the console's mesh workflow (load, touch the landmarks with
// the tip, register, pick targets on the surface; issue 8) can be tried on the simulated cath
// lab without a segmentation. Documented in docs/cli.md.
#include <iomanip>
#include <iostream>
#include <string>

#include "args.hpp"
#include "bench_output.hpp"
#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/anatomy/triangle_mesh.hpp"
#include "cathnav/sim/plant.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "commands.hpp"

namespace cathnav::cli {

int runChamberMesh(const std::vector<std::string>& argv) {
  const Args a(argv, {}, {"plant", "out", "rings", "segments"});
  const std::string out = a.requiredStr("out");
  const auto dot = out.find_last_of('.');
  const std::string ext = dot == std::string::npos ? std::string() : out.substr(dot);
  if (ext != ".stl" && ext != ".ply") throw UsageError("--out must end in .stl or .ply (the formats the console reads)");
  const int rings = static_cast<int>(a.integer("rings", 48, 2, 1000));
  const int segments = static_cast<int>(a.integer("segments", 96, 3, 2000));
  const sim::PlantParams params = sim::loadPlantParams(a.str("plant", defaultPlantPath()));
  if (!params.chamber.mesh_file.empty()) {
    // That wall is already a mesh file; an ellipsoid would not be the wall the tip touches.
    std::cerr << "cathnav-cli chamber-mesh: this plant's wall is the mesh " << params.chamber.mesh_file
              << " (load that file in the console)\n";
    return 1;
  }
  anatomy::TriangleMesh mesh = anatomy::ellipsoidMesh(params.chamber.semi_axes_mm, rings, segments);
  mesh.name = params.name + "-chamber";
  if (ext == ".stl") anatomy::saveMeshAsciiStl(mesh, out);
  else anatomy::saveMeshPly(mesh, out);

  const sim::CathLabPlant plant(params);
  std::cout << "wrote " << out << ": plant '" << params.name << "' chamber, " << mesh.faces.size() << " faces, "
            << mesh.vertices.size() << " vertices, in the chamber frame (mm)\n";
  std::cout << "landmarks on the mesh (type these as the mesh point, touch the landmark with the tip):\n";
  std::cout << std::fixed << std::setprecision(2);
  for (const auto& lm : plant.landmarks()) {
    const Eigen::Vector3d& p = lm.wall_point_mm;
    std::cout << "  " << std::left << std::setw(20) << lm.name << std::right << std::setw(9) << p.x() << std::setw(9)
              << p.y() << std::setw(9) << p.z() << '\n';
  }
  const Eigen::Matrix3d R = sim::frameFromXY(params.chamber.axis_x, params.chamber.axis_y);
  const Eigen::Vector3d& c = params.chamber.center_mm;
  std::cout << "the chamber at rest in the tracker frame (what a perfect registration finds, before breathing):\n";
  std::cout << std::setprecision(4);
  for (int r = 0; r < 3; ++r) {
    std::cout << "  " << std::setw(9) << R(r, 0) << std::setw(9) << R(r, 1) << std::setw(9) << R(r, 2) << "   "
              << std::setw(10) << c[r] << '\n';
  }
  return 0;
}

}  // namespace cathnav::cli
