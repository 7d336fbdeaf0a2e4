// Half neighbour list (each pair once) built from linked cells with a Verlet
// skin, stored as compressed rows. A pair belongs to the row of its member with
// the lower id, and rows are sorted by the partner's id; the transposed index
// (the pairs in which a particle is the higher-id member) is sorted by owner id.
// So every particle's force is summed over its partners in id order, whatever
// the storage order, the thread count or the rank count.
//
// The pairs' contact histories are the contact layer's (contact/pair_contacts.hpp),
// indexed like the list's pairs.
#pragma once
#include <cstdint>
#include <vector>

#include "core/domain.hpp"
#include "particles/particles.hpp"

namespace tribo {

// How this rank's cells treat each axis.
struct CellLayout {
  bool wrap[3] = {false, false, false};  // periodic cells: the axis is periodic and this rank holds all of it
  bool shift[3] = {false, false, false};  // periodic but cut between ranks: bin at the image nearest `centre`
  Vec3 centre;
};

// The owner of a pair in the rows of particles [b0, b1), a run within one aligned 256 (b0 and b1 - 1
// differ only in their low byte), from its low byte: the contact pass streams a byte a pair instead of an int.
class OwnerInBlock {
 public:
  explicit OwnerInBlock(std::int64_t b0) : base_(static_cast<std::size_t>(b0) & ~std::size_t{255}) {}
  std::size_t operator()(std::uint8_t low) const { return base_ + low; }

 private:
  std::size_t base_;
};

class NeighborList {
 public:
  void set_skin(double skin) { skin_ = skin; }
  double skin() const { return skin_; }

  // True when one of the first n_owned particles moved more than skin/2 since
  // the last build (x against x_listed).
  bool needs_rebuild(const Particles &p, std::size_t n_owned) const;
  // The same test on owned particle i, now at x (a non-finite position counts as moved, so that it is
  // caught at the build). It reads x_listed rounded to single precision, and allows for the rounding:
  // 12 B a particle-step from memory instead of 24, and never a move past skin/2 missed.
  bool moved_too_far(std::size_t i, const Vec3 &x) const {
    const ListedPoint &r = reference_[i];
    const Vec3 d{x.x - static_cast<double>(r.x), x.y - static_cast<double>(r.y), x.z - static_cast<double>(r.z)};
    return !(norm2(d) <= moved_limit2_);
  }
  // The list was built for this many particles (else it needs a rebuild whatever moved).
  bool fits(const Particles &p) const { return first_.size() == p.size() + 1; }
  // Rebuilds the list from the positions at the build (x_listed) of all local
  // particles, owned ones first; a pair of two ghosts is left out.
  void build(const Particles &p, const Domain &domain, std::size_t n_owned, const CellLayout &layout);
  // One process, every particle owned: wraps the positions into the periodic
  // directions, marks them as listed, and rebuilds.
  void rebuild(Particles &p, const Domain &domain);

  // the owned particles' x_listed in single precision, as moved_too_far() reads them
  struct ListedPoint {
    float x, y, z;
  };
  const ListedPoint *reference() const { return reference_.data(); }
  std::size_t pair_count() const { return partner_.size(); }
  std::size_t owned() const { return n_owned_; }
  std::int64_t builds() const { return builds_; }
  void set_builds(std::int64_t b) { builds_ = b; }

  // compressed rows: pairs of i are first()[i] .. first()[i+1], partner j in partner()[k]
  const std::vector<std::int64_t> &first() const { return first_; }
  const std::vector<int> &owner() const { return owner_; }  // i of pair k
  // i of pair k modulo 256: within an aligned run of 256 particles that gives i, from a byte (see OwnerInBlock)
  const std::vector<std::uint8_t> &owner_low() const { return owner_low_; }
  const std::vector<int> &partner() const { return partner_; }  // j of pair k
  // transposed: pairs where particle j is the partner are
  // by_partner()[by_partner_first()[j] .. by_partner_first()[j+1]], pair indices (under 2^31: checked at the build)
  const std::vector<std::int64_t> &by_partner_first() const { return by_partner_first_; }
  const std::vector<int> &by_partner() const { return by_partner_; }
  // the particle whose transposed row holds place s (the pair's partner)
  const std::vector<int> &by_partner_particle() const { return by_partner_particle_; }
  // per particle j: the lowest owner of a pair in its transposed row (else j)
  const std::vector<int> &lowest_source() const { return lowest_source_; }
  // per row i: the lowest source of i and of its partners, and its highest partner (else i), so that a
  // run of rows can tell at once whether one thread computes every pair of every particle it touches
  const std::vector<int> &row_lowest_source() const { return row_lowest_source_; }
  const std::vector<int> &row_highest_partner() const { return row_highest_partner_; }
  // the same over each aligned run of 256 rows (the pair pass's blocks), so that a whole block's are one read
  static constexpr std::size_t kRowRun = 256;
  const std::vector<int> &run_lowest_source() const { return run_lowest_source_; }
  const std::vector<int> &run_highest_partner() const { return run_highest_partner_; }

 private:
  std::vector<std::int64_t> first_;
  std::vector<int> owner_;
  std::vector<std::uint8_t> owner_low_;
  std::vector<int> partner_;
  std::vector<std::int64_t> by_partner_first_;
  std::vector<int> by_partner_, by_partner_particle_;
  std::vector<int> lowest_source_;
  std::vector<int> row_lowest_source_, row_highest_partner_;
  std::vector<int> run_lowest_source_, run_highest_partner_;
  void bin(const Particles &p, const Domain &domain, const CellLayout &layout);

  double skin_ = 0;
  // the owned particles' x_listed in single precision, and the square of the move that needs a rebuild
  std::vector<ListedPoint> reference_;
  double moved_limit2_ = 0;
  void set_reference(const Particles &p);
  std::int64_t builds_ = 0;
  std::size_t n_owned_ = 0;
  // cells
  Vec3 cell_lo_;
  double cell_size_ = 0;
  int nc_[3] = {1, 1, 1};
  int axis_[3] = {2, 1, 0};  // the cells' layout, from its slowest axis to its fastest
  std::vector<int> cell_of_;
  std::vector<std::int64_t> cell_start_;
  // the particles in cell order, as the sweep reads them: one stream, not a gather by index
  struct BinnedPoint {
    Vec3 x;  // x_listed
    double radius;
    std::int64_t id;
    int index;
  };
  std::vector<BinnedPoint> binned_;
  bool cells_repeat_ = false;  // a wrapped axis of under 3 cells: a cell can neighbour another twice
  std::vector<std::int64_t> count_;  // scratch reused between builds
  std::vector<std::vector<int>> found_;  // per thread: the partners of its rows, as a build finds them
};

}  // namespace tribo
