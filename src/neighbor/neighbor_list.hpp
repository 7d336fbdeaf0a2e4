// Half neighbour list (each pair once, i < j) built from linked cells with a
// Verlet skin, stored as compressed rows. Per-pair contact history lives beside
// the list and is carried over at every rebuild. A transposed index (the pairs
// in which a particle is the second member) lets forces be gathered per
// particle in a fixed order, so results do not depend on the thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "contact/laws/contact_geometry.hpp"
#include "io/binary.hpp"
#include "neighbor/domain.hpp"
#include "particles/particles.hpp"

namespace tribo {

class NeighborList {
 public:
  void set_skin(double skin) { skin_ = skin; }
  double skin() const { return skin_; }

  // True when some particle moved more than skin/2 since the last build.
  bool needs_rebuild(const Particles &p) const;
  // Rebuilds the list (wrapping periodic positions first) and carries history over.
  void build(Particles &p, const Domain &domain);

  std::size_t pair_count() const { return partner_.size(); }
  // The list and its history exactly as they are (checkpoints), so that a resumed
  // run sums its pairs in the same order as an uninterrupted one.
  void save(ByteWriter &w) const;
  void load(ByteReader &r);
  std::int64_t builds() const { return builds_; }

  // compressed rows: pairs of i are first_[i] .. first_[i+1], partner j in partner_[k]
  std::vector<std::int64_t> first_;
  std::vector<int> owner_;                // i of pair k
  std::vector<int> partner_;              // j of pair k
  std::vector<ContactHistory> history_;   // per pair k
  // transposed: pairs where particle j is the partner are
  // by_partner_[by_partner_first_[j] .. by_partner_first_[j+1]]
  std::vector<std::int64_t> by_partner_first_;
  std::vector<std::int64_t> by_partner_;

 private:
  void bin(const Particles &p, const Domain &domain);

  double skin_ = 0;
  std::int64_t builds_ = 0;
  std::vector<Vec3> x_at_build_;
  // cells
  Vec3 cell_lo_;
  double cell_size_ = 0;
  int nc_[3] = {1, 1, 1};
  std::vector<int> cell_of_;
  std::vector<std::int64_t> cell_start_;
  std::vector<int> cell_members_;
  // scratch reused between builds
  std::vector<std::int64_t> old_first_;
  std::vector<int> old_partner_;
  std::vector<ContactHistory> old_history_;
  std::vector<std::int64_t> count_;
};

}  // namespace tribo
