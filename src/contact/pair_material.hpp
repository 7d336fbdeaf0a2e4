// The table of effective constants of every pair of materials (PairMaterial), computed
// once at set-up from the scenario (docs/model.md section 1).
#pragma once
#include <vector>

#include "laws/pair_material.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

// Table indexed [a * n + b], symmetric; materials include the walls' ones.
struct PairTable {
  int n = 0;
  std::vector<PairMaterial> pairs;
  std::vector<double> work_function;  // V, per material
  const PairMaterial &operator()(int a, int b) const { return pairs[static_cast<std::size_t>(a * n + b)]; }
};

PairTable make_pair_table(const Scenario &sc);
double effective_modulus(const MaterialSpec &a, const MaterialSpec &b, bool real);
double effective_shear_modulus(const MaterialSpec &a, const MaterialSpec &b);

}  // namespace tribo
