// The processes of a run and the few collective operations the engine needs.
// Built with MPI (TRIBODEM_MPI) and started by mpirun or srun, it spans
// MPI_COMM_WORLD; otherwise it is one rank and every operation is a copy.
// mpi.h stays in comm.cpp: the rest of the code sees only these calls.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace tribo {

class Comm {
 public:
  // MPI_COMM_WORLD once MpiSession has started it, else a single rank.
  static const Comm &world();
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  bool parallel() const { return size_ > 1; }
  // How many of the ranks run on this machine (they share its cores).
  int ranks_here() const { return ranks_here_; }

  bool any(bool mine) const;
  std::int64_t sum(std::int64_t mine) const;
  void sum(std::vector<std::int64_t> &values) const;  // element-wise, in place
  double min(double mine) const;
  double max(double mine) const;
  void min(std::vector<double> &values) const;  // element-wise, in place
  void max(std::vector<double> &values) const;

  // Everyone's vector, concatenated in rank order, on every rank.
  template <typename T>
  std::vector<T> all_gather(const std::vector<T> &mine) const {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!parallel()) return mine;
    std::vector<unsigned char> raw;
    all_gather_raw(mine.data(), mine.size() * sizeof(T), raw);
    return from_bytes<T>(raw);
  }
  // The same, on the root only (empty elsewhere).
  template <typename T>
  std::vector<T> gather(const std::vector<T> &mine) const {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!parallel()) return mine;
    std::vector<unsigned char> raw;
    gather_raw(mine.data(), mine.size() * sizeof(T), raw);
    return from_bytes<T>(raw);
  }
  // send[r] goes to rank r; returns what each rank sent here, by rank.
  std::vector<std::vector<unsigned char>> all_to_all(const std::vector<std::vector<unsigned char>> &send) const;
  // The same with the sizes known on both sides, without copies: send holds the
  // bytes for rank 0, then rank 1, ...; recv gets rank 0's, then rank 1's, ...
  void all_to_all(const void *send, const std::vector<std::size_t> &send_bytes, void *recv,
                  const std::vector<std::size_t> &recv_bytes) const;
  // Point to point with a few ranks only: sends[k] goes to rank to[k]; recvs[k]
  // (sized by the caller) comes from rank from[k]. For the ghosts of every step,
  // which only the ranks whose regions touch exchange.
  void exchange(const std::vector<int> &to, const std::vector<std::vector<unsigned char>> &sends,
                const std::vector<int> &from, std::vector<std::vector<unsigned char>> &recvs) const;
  // The root's bytes, on every rank.
  void broadcast(std::vector<unsigned char> &bytes) const;

  // Every rank throws the same Error when any rank has one: the lowest such
  // rank's, so that no rank is left waiting in a collective the others skipped.
  void agree(const Error *mine) const;

 private:
  template <typename T>
  static std::vector<T> from_bytes(const std::vector<unsigned char> &raw) {
    std::vector<T> out(raw.size() / sizeof(T));
    if (!raw.empty()) std::memcpy(out.data(), raw.data(), raw.size());
    return out;
  }
  void all_gather_raw(const void *data, std::size_t bytes, std::vector<unsigned char> &out) const;
  void gather_raw(const void *data, std::size_t bytes, std::vector<unsigned char> &out) const;

  friend class MpiSession;
  int rank_ = 0, size_ = 1, ranks_here_ = 1;
};

// Starts MPI for the life of main() when the process was launched by mpirun
// or srun (their environment says so); a plain run stays a single process.
class MpiSession {
 public:
  MpiSession(int &argc, char **&argv);
  ~MpiSession();
  MpiSession(const MpiSession &) = delete;
  MpiSession &operator=(const MpiSession &) = delete;
  // Ends every rank at once after an error on one (MPI_Abort); a no-op alone.
  static void abort(int code);

 private:
  bool started_ = false;
};

// Whether this executable was built with MPI.
bool built_with_mpi();

}  // namespace tribo
