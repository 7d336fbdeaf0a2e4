#include "field/conductors.hpp"

#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"

namespace tribo {

namespace {

bool conducting(const Wall &w) { return w.electrical == WallElectrical::Grounded; }

// The images of a set of planes close on themselves (and the direct sum's
// reflections give the field of grounded planes) only where every two planes
// are parallel or perpendicular.
bool aligned(const Vec3 &a, const Vec3 &b) {
  const double c = std::fabs(dot(a, b));
  return c < 1e-9 || std::fabs(c - 1) < 1e-9;
}

// A plane behind another of the same orientation is screened by it: the
// granules never see it, and its images would be wrong.
bool screened(const Wall &w, const std::vector<Wall> &walls) {
  for (const Wall &o : walls)
    if (&o != &w && conducting(o) && dot(o.normal, w.normal) > 1 - 1e-9 &&
        dot(o.point - w.point, w.normal) > 0)
      return true;
  return false;
}

// the free wall's index in the scenario's [[wall]] list
std::size_t free_index(const std::vector<Wall> &walls, const Wall &w) {
  std::size_t k = 0;
  for (const Wall &o : walls) {
    if (&o == &w) break;
    k += !o.container_face;
  }
  return k;
}
bool explicit_kind(const Scenario &sc, const std::vector<Wall> &walls, const Wall &w) {
  return sc.walls[free_index(walls, w)].electrical.has_value();
}
SourcePlace free_wall_place(const Scenario &sc, const std::vector<Wall> &walls, const Wall &w) {
  const std::size_t k = free_index(walls, w);
  return sc.place_of(fmt::format("wall[{}].{}", k, explicit_kind(sc, walls, w) ? "electrical" : "name"));
}

}  // namespace

void choose_imaged_walls(const Scenario &sc, std::vector<Wall> &walls) {
  for (Wall &w : walls) w.imaged = false;
  const bool solved = sc.field_solver != FieldSolverKind::None;
  for (const Wall &w : walls) {
    if (!solved || w.container_face || !conducting(w)) continue;
    const std::string what = fmt::format("wall '{}' is grounded{}", w.name, explicit_kind(sc, walls, w)
                                             ? "" : " (the container's electrical kind, taken by default)");
    if (sc.field_solver == FieldSolverKind::Mesh)
      throw Error(what + ", but field.solver = \"mesh\" takes only the container's faces as conductors, so the field "
                         "would miss its images. Supported: field.solver = \"direct\" (images of free grounded planes), "
                         "or this wall as electrical = \"insulating\" or \"inert\", or the plane as a face of the container",
                  free_wall_place(sc, walls, w), "wall.electrical");
    if (!sc.electrodes.empty())
      throw Error(what + ", but the electrodes' field is solved in the box without free walls. Supported: electrodes "
                         "with the container's faces as the only conductors; make this wall electrical = \"insulating\" "
                         "or \"inert\"",
                  free_wall_place(sc, walls, w), "wall.electrical");
  }
  if (!solved) return;
  // the mesh holds the box's conducting faces as boundary conditions, whatever field.images says
  for (Wall &w : walls)
    w.imaged = conducting(w) && (sc.field_solver == FieldSolverKind::Mesh ? w.container_face
                                                                           : sc.field_images && !screened(w, walls));
  for (const Wall &w : walls) {
    if (!w.imaged || w.container_face) continue;
    for (const Wall &o : walls)
      if (o.imaged && &o != &w && !aligned(o.normal, w.normal))
        throw Error(fmt::format("wall '{}' is grounded and neither parallel nor perpendicular to the conducting '{}': "
                                "the images of field.solver = \"direct\" give the field of grounded planes only when "
                                "every two are parallel or perpendicular. Supported: align the wall, make it (or '{}') "
                                "electrical = \"insulating\", or set field.images = false",
                                w.name, o.name, o.name),
                    free_wall_place(sc, walls, w), "wall.electrical");
  }
}

}  // namespace tribo
