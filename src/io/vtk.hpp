// ParaView files: VTK XML PolyData (.vtp) of the particles (points with
// radius, velocity, species, charge) and of the walls (quads), and the .pvd
// time collections that tie the snapshots together.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "field/field_solver.hpp"
#include "particles/particles.hpp"
#include "walls/wall.hpp"

namespace tribo {

// The points carry radius, velocity, angular velocity, species (an index into the
// field data "species_names"), charge, charge over mass (C/kg), force (N), the
// field of the other charges and the images at the centre (V/m) and id.
std::string particles_vtp(const Particles &p, const std::vector<std::string> &species_names);
// Each wall drawn as a rectangle: container faces span the box, free planes a square of `extent`;
// the cells carry the wall's index, name and the charge it took (`charges`, C).
std::string walls_vtp(const std::vector<Wall> &walls, const std::vector<Vec3> &points, Vec3 box_lo, Vec3 box_size,
                      double extent, const std::vector<double> &charges);

// The mesh solver's grid as VTK XML ImageData (.vti): the potential of the smoothed
// charges, its field (central differences), and the external field at the nodes.
std::string grid_vti(const GridView &g, const std::function<Vec3(const Vec3 &)> &external_field);

class PvdCollection {
 public:
  explicit PvdCollection(std::filesystem::path file) : file_(std::move(file)) {}
  void add(double time, const std::string &relative_file);  // rewrites the .pvd atomically
  const std::vector<std::pair<double, std::string>> &entries() const { return entries_; }
  void restore(std::vector<std::pair<double, std::string>> entries) { entries_ = std::move(entries); }

 private:
  std::filesystem::path file_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace tribo
