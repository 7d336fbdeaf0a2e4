#include "particles/particles.hpp"

namespace tribo {

void Particles::add(std::int64_t pid, int sp, int mat, Vec3 pos, Vec3 vel, double r, double density, double q) {
  const std::size_t i = size();
  resize(i + 1);
  id[i] = pid; label[i] = pid; species[i] = sp; material[i] = mat; x[i] = pos; v[i] = vel;
  radius[i] = r;
  mass[i] = sphere_mass(density, r);
  charge[i] = q;
}

}  // namespace tribo
