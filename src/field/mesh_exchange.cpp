// The mesh's grid between ranks: each rank's brick of spread charges to the owners of its z
// planes, the planes transposed to row blocks for the solve along z and back, the potential
// back to the bricks for the gather, and the whole grid gathered on the root for output.
#include <algorithm>
#include <cstring>

#include "field/mesh_solver_impl.hpp"
#include "parallel/comm.hpp"

namespace tribo {

void MeshSolver::gather_grid() {
  if (!comm_) return;
  // the slabs are consecutive planes in rank order: gathered, they are the grid
  std::vector<double> mine(slab_, slab_ + static_cast<std::size_t>(c1_ - c0_) * plane_);
  full_ = comm_->gather(mine);
}

// Under MPI: the part of brick `bk` (a0, a1, b0, b1, c0, c1) in rank r's planes
int MeshSolver::brick_planes(const int *bk, std::size_t r, int &z0, int &z1) const {
  z0 = std::max(bk[4], c_first_[r]);
  z1 = std::min(bk[5], c_first_[r + 1]);
  return (z1 > z0 && bk[1] > bk[0] && bk[3] > bk[2]) ? (z1 - z0) * (bk[3] - bk[2]) : 0;  // lines of the piece
}

// Under MPI: each rank's brick goes in pieces to the owners of its planes, which add them up.
void MeshSolver::bricks_to_slabs() {
  const auto ranks = static_cast<std::size_t>(comm_->size());
  const int me[6] = {brick_lo_[0], brick_hi_[0], brick_lo_[1], brick_hi_[1], brick_lo_[2], brick_hi_[2]};
  bricks_ = comm_->all_gather(std::vector<int>(me, me + 6));  // everyone's, so that both sides know the sizes
  std::vector<std::size_t> sent(ranks), got(ranks);
  std::size_t total_sent = 0, total_got = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    int z0, z1;
    sent[r] = static_cast<std::size_t>(brick_planes(me, r, z0, z1)) * static_cast<std::size_t>(me[1] - me[0]) * 8;
    const int *bk = bricks_.data() + 6 * r;
    got[r] = static_cast<std::size_t>(brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) *
             static_cast<std::size_t>(bk[1] - bk[0]) * 8;
    total_sent += sent[r];
    total_got += got[r];
  }
  std::vector<std::int64_t> out(total_sent / 8), in(total_got / 8);
  std::int64_t *o = out.data();
  const std::size_t width = static_cast<std::size_t>(me[1] - me[0]);
  for (std::size_t r = 0; r < ranks; ++r) {
    int z0, z1;
    if (!brick_planes(me, r, z0, z1)) continue;
    for (int c = z0; c < z1; ++c)
      for (int b = me[2]; b < me[3]; ++b, o += width) std::memcpy(o, brick_acc_.data() + brick_index(me[0], b, c), width * 8);
  }
  comm_->all_to_all(out.data(), sent, in.data(), got);
  auto *acc = reinterpret_cast<std::int64_t *>(slab_);
  std::fill(acc, acc + static_cast<std::size_t>(c1_ - c0_) * plane_, std::int64_t{0});
  const std::size_t nx = static_cast<std::size_t>(axis_[0].n);
  const std::int64_t *from = in.data();
  for (std::size_t r = 0; r < ranks; ++r) {  // integers: the order of the sums does not matter
    const int *bk = bricks_.data() + 6 * r;
    int z0, z1;
    if (!brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) continue;
    for (int c = z0; c < z1; ++c)
      for (int b = bk[2]; b < bk[3]; ++b) {
        std::int64_t *row = acc + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx;
        for (int a = bk[0]; a < bk[1]; ++a) row[a] += *from++;
      }
  }
}

// planes [c0, c1) x all rows  <->  all planes x rows [b0, b1), through one
// buffer each way (rank by rank, plane by plane, row by row)
void MeshSolver::transpose(bool to_rows) {
  const auto ranks = static_cast<std::size_t>(comm_->size());
  const std::size_t nx = static_cast<std::size_t>(axis_[0].n), line = nx * 8;
  std::vector<std::size_t> sent(ranks), got(ranks);
  for (std::size_t r = 0; r < ranks; ++r) {
    const std::size_t their_planes = static_cast<std::size_t>(c_first_[r + 1] - c_first_[r]);
    const std::size_t their_rows = static_cast<std::size_t>(b_first_[r + 1] - b_first_[r]);
    const std::size_t my_planes = static_cast<std::size_t>(c1_ - c0_), my_rows = static_cast<std::size_t>(b1_ - b0_);
    sent[r] = (to_rows ? my_planes * their_rows : my_rows * their_planes) * line;
    got[r] = (to_rows ? their_planes * my_rows : their_rows * my_planes) * line;
  }
  std::size_t total_sent = 0, total_got = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    total_sent += sent[r];
    total_got += got[r];
  }
  send_buf_.resize(total_sent / 8);
  recv_buf_.resize(total_got / 8);
  double *out = send_buf_.data();
  for (std::size_t r = 0; r < ranks; ++r) {
    if (to_rows) {  // my planes, r's rows
      for (int c = c0_; c < c1_; ++c)
        for (int b = b_first_[r]; b < b_first_[r + 1]; ++b, out += nx)
          std::memcpy(out, slab_ + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx, line);
    } else {  // my rows, r's planes
      for (int c = c_first_[r]; c < c_first_[r + 1]; ++c)
        for (int b = b0_; b < b1_; ++b, out += nx)
          std::memcpy(out, rows_.data() + static_cast<std::size_t>(b - b0_) * block_ + static_cast<std::size_t>(c) * nx, line);
    }
  }
  comm_->all_to_all(send_buf_.data(), sent, recv_buf_.data(), got);
  const double *in = recv_buf_.data();
  for (std::size_t r = 0; r < ranks; ++r) {
    if (to_rows) {
      for (int c = c_first_[r]; c < c_first_[r + 1]; ++c)
        for (int b = b0_; b < b1_; ++b, in += nx)
          std::memcpy(rows_.data() + static_cast<std::size_t>(b - b0_) * block_ + static_cast<std::size_t>(c) * nx, in, line);
    } else {
      for (int c = c0_; c < c1_; ++c)
        for (int b = b_first_[r]; b < b_first_[r + 1]; ++b, in += nx)
          std::memcpy(slab_ + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx, in, line);
    }
  }
}

// Under MPI: the potential on this rank's brick, from the owners of its planes
// (the bricks' exchange backwards).
void MeshSolver::potential_to_brick() {
  if (!comm_) return;
  const auto ranks = static_cast<std::size_t>(comm_->size());
  const int *me = bricks_.data() + 6 * rank_;
  std::vector<std::size_t> sent(ranks), got(ranks);
  std::size_t total_sent = 0, total_got = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    int z0, z1;
    const int *bk = bricks_.data() + 6 * r;
    sent[r] = static_cast<std::size_t>(brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) *
              static_cast<std::size_t>(bk[1] - bk[0]) * 8;
    got[r] = static_cast<std::size_t>(brick_planes(me, r, z0, z1)) * static_cast<std::size_t>(me[1] - me[0]) * 8;
    total_sent += sent[r];
    total_got += got[r];
  }
  std::vector<double> out(total_sent / 8);
  brick_phi_.assign(brick_size(), 0.0);
  std::vector<double> in(total_got / 8);
  const std::size_t nx = static_cast<std::size_t>(axis_[0].n);
  double *o = out.data();
  for (std::size_t r = 0; r < ranks; ++r) {
    const int *bk = bricks_.data() + 6 * r;
    int z0, z1;
    if (!brick_planes(bk, static_cast<std::size_t>(rank_), z0, z1)) continue;
    const std::size_t width = static_cast<std::size_t>(bk[1] - bk[0]);
    for (int c = z0; c < z1; ++c)
      for (int b = bk[2]; b < bk[3]; ++b, o += width)
        std::memcpy(o, slab_ + static_cast<std::size_t>(c - c0_) * plane_ + static_cast<std::size_t>(b) * nx + bk[0], width * 8);
  }
  comm_->all_to_all(out.data(), sent, in.data(), got);
  const double *from = in.data();
  const std::size_t width = static_cast<std::size_t>(me[1] - me[0]);
  for (std::size_t r = 0; r < ranks; ++r) {
    int z0, z1;
    if (!brick_planes(me, r, z0, z1)) continue;
    for (int c = z0; c < z1; ++c)
      for (int b = me[2]; b < me[3]; ++b, from += width)
        std::memcpy(brick_phi_.data() + brick_index(me[0], b, c), from, width * 8);
  }
}

}  // namespace tribo
