#include "walls/wall.hpp"

namespace tribo {

std::vector<Wall> make_walls(const Scenario &sc) {
  std::vector<Wall> walls;
  const auto &c = sc.container;
  const char *axis = "xyz";
  for (int k = 0; k < 3; ++k) {
    if (k < 2 && c.periodic[k]) continue;
    for (int side = 0; side < 2; ++side) {
      if (k == 2 && side == 1 && c.open_top) continue;
      Wall w;
      w.name = std::string(1, axis[k]) + (side == 0 ? "-" : "+");
      w.point = c.origin;
      Vec3 n;
      n[k] = side == 0 ? 1.0 : -1.0;
      if (side == 1) w.point[k] += c.size[k];
      w.normal = n;
      w.material = c.material;
      w.moves = true;
      w.container_face = true;
      w.electrical = k < 2 ? c.side_electrical : c.electrical;
      for (const auto &e : sc.electrodes)
        if (e.axis == k && e.side == side) {
          w.electrode = true;
          w.electrical = WallElectrical::Grounded;  // a conductor: charge goes to the supply, images form
        }
      walls.push_back(w);
    }
  }
  for (const auto &f : sc.walls) {
    Wall w;
    w.name = f.name;
    w.point = f.point;
    w.normal = f.normal;
    w.material = f.material;
    w.moves = f.moves_with_container;
    w.electrical = f.electrical.value_or(c.electrical);
    walls.push_back(w);
  }
  return walls;
}

}  // namespace tribo
