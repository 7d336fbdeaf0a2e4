#include "parallel/comm.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

#ifdef TRIBODEM_MPI
#include <mpi.h>
#endif

namespace tribo {
namespace {
Comm g_world;
}

const Comm &Comm::world() { return g_world; }

bool built_with_mpi() {
#ifdef TRIBODEM_MPI
  return true;
#else
  return false;
#endif
}

#ifdef TRIBODEM_MPI

namespace {
bool launched_by_mpi() {
  for (const char *v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "SLURM_PROCID"})
    if (std::getenv(v)) return true;
  return false;
}

int as_int(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error("a message between ranks is over 2 GiB: use more ranks");
  return static_cast<int>(n);
}

std::vector<int> displacements(const std::vector<int> &counts) {
  std::vector<int> d(counts.size(), 0);
  for (std::size_t r = 1; r < counts.size(); ++r) d[r] = d[r - 1] + counts[r - 1];
  return d;
}
}  // namespace

MpiSession::MpiSession(int &argc, char **&argv) {
  if (!launched_by_mpi()) return;
  int provided = 0;
  // only the main thread calls MPI; OpenMP threads work between the calls
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  started_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &g_world.size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &g_world.ranks_here_);
  MPI_Comm_free(&node);
}

MpiSession::~MpiSession() {
  if (started_) MPI_Finalize();
}

void MpiSession::abort(int code) {
  if (g_world.parallel()) MPI_Abort(MPI_COMM_WORLD, code);
}

bool Comm::any(bool mine) const {
  if (!parallel()) return mine;
  int in = mine ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return out != 0;
}

std::int64_t Comm::sum(std::int64_t mine) const {
  if (!parallel()) return mine;
  std::int64_t out = 0;
  MPI_Allreduce(&mine, &out, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return out;
}

void Comm::sum(std::vector<std::int64_t> &values) const {
  if (!parallel() || values.empty()) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), as_int(values.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
}

double Comm::min(double mine) const {
  if (!parallel()) return mine;
  double out = 0;
  MPI_Allreduce(&mine, &out, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  return out;
}

double Comm::max(double mine) const {
  if (!parallel()) return mine;
  double out = 0;
  MPI_Allreduce(&mine, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

void Comm::min(std::vector<double> &values) const {
  if (!parallel() || values.empty()) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), as_int(values.size()), MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
}

void Comm::max(std::vector<double> &values) const {
  if (!parallel() || values.empty()) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), as_int(values.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}

void Comm::all_gather_raw(const void *data, std::size_t bytes, std::vector<unsigned char> &out) const {
  const int mine = as_int(bytes);
  std::vector<int> counts(static_cast<std::size_t>(size_));
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  const auto displ = displacements(counts);
  out.resize(static_cast<std::size_t>(displ.back() + counts.back()));
  MPI_Allgatherv(data, mine, MPI_BYTE, out.data(), counts.data(), displ.data(), MPI_BYTE, MPI_COMM_WORLD);
}

void Comm::gather_raw(const void *data, std::size_t bytes, std::vector<unsigned char> &out) const {
  const int mine = as_int(bytes);
  std::vector<int> counts(static_cast<std::size_t>(size_));
  MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> displ;
  if (root()) {
    displ = displacements(counts);
    out.resize(static_cast<std::size_t>(displ.back() + counts.back()));
  }
  MPI_Gatherv(data, mine, MPI_BYTE, out.data(), counts.data(), displ.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
}

std::vector<std::vector<unsigned char>> Comm::all_to_all(const std::vector<std::vector<unsigned char>> &send) const {
  if (!parallel()) return send;
  const std::size_t n = static_cast<std::size_t>(size_);
  std::vector<int> scount(n), rcount(n);
  for (std::size_t r = 0; r < n; ++r) scount[r] = as_int(send[r].size());
  MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD);
  const auto sdispl = displacements(scount), rdispl = displacements(rcount);
  std::vector<unsigned char> sbuf(static_cast<std::size_t>(sdispl.back() + scount.back()));
  for (std::size_t r = 0; r < n; ++r)
    if (!send[r].empty()) std::memcpy(sbuf.data() + sdispl[r], send[r].data(), send[r].size());
  std::vector<unsigned char> rbuf(static_cast<std::size_t>(rdispl.back() + rcount.back()));
  MPI_Alltoallv(sbuf.data(), scount.data(), sdispl.data(), MPI_BYTE, rbuf.data(), rcount.data(), rdispl.data(),
                MPI_BYTE, MPI_COMM_WORLD);
  std::vector<std::vector<unsigned char>> out(n);
  for (std::size_t r = 0; r < n; ++r) out[r].assign(rbuf.begin() + rdispl[r], rbuf.begin() + rdispl[r] + rcount[r]);
  return out;
}

void Comm::all_to_all(const void *send, const std::vector<std::size_t> &send_bytes, void *recv,
                      const std::vector<std::size_t> &recv_bytes) const {
  const std::size_t n = static_cast<std::size_t>(size_);
  std::vector<int> sc(n), rc(n);
  for (std::size_t r = 0; r < n; ++r) {
    sc[r] = as_int(send_bytes[r]);
    rc[r] = as_int(recv_bytes[r]);
  }
  const auto sd = displacements(sc), rd = displacements(rc);
  as_int(static_cast<std::size_t>(sd.back()) + send_bytes.back());
  as_int(static_cast<std::size_t>(rd.back()) + recv_bytes.back());
  MPI_Alltoallv(send, sc.data(), sd.data(), MPI_BYTE, recv, rc.data(), rd.data(), MPI_BYTE, MPI_COMM_WORLD);
}

void Comm::exchange(const std::vector<int> &to, const std::vector<std::vector<unsigned char>> &sends,
                    const std::vector<int> &from, std::vector<std::vector<unsigned char>> &recvs) const {
  std::vector<MPI_Request> requests;
  requests.reserve(to.size() + from.size());
  for (std::size_t k = 0; k < from.size(); ++k) {
    requests.emplace_back();
    MPI_Irecv(recvs[k].data(), as_int(recvs[k].size()), MPI_BYTE, from[k], 7, MPI_COMM_WORLD, &requests.back());
  }
  for (std::size_t k = 0; k < to.size(); ++k) {
    requests.emplace_back();
    MPI_Isend(sends[k].data(), as_int(sends[k].size()), MPI_BYTE, to[k], 7, MPI_COMM_WORLD, &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
}

void Comm::broadcast(std::vector<unsigned char> &bytes) const {
  if (!parallel()) return;
  std::uint64_t n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  bytes.resize(static_cast<std::size_t>(n));
  // in pieces under 2 GiB
  constexpr std::size_t kPiece = std::size_t{1} << 30;
  for (std::size_t at = 0; at < bytes.size(); at += kPiece)
    MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)), MPI_BYTE, 0, MPI_COMM_WORLD);
}

#else  // a single process

MpiSession::MpiSession(int &, char **&) {}
MpiSession::~MpiSession() = default;
void MpiSession::abort(int) {}
bool Comm::any(bool mine) const { return mine; }
std::int64_t Comm::sum(std::int64_t mine) const { return mine; }
void Comm::sum(std::vector<std::int64_t> &) const {}
double Comm::min(double mine) const { return mine; }
double Comm::max(double mine) const { return mine; }
void Comm::min(std::vector<double> &) const {}
void Comm::max(std::vector<double> &) const {}
void Comm::all_gather_raw(const void *data, std::size_t bytes, std::vector<unsigned char> &out) const {
  const auto *b = static_cast<const unsigned char *>(data);
  out.assign(b, b + bytes);
}
void Comm::gather_raw(const void *data, std::size_t bytes, std::vector<unsigned char> &out) const {
  all_gather_raw(data, bytes, out);
}
std::vector<std::vector<unsigned char>> Comm::all_to_all(const std::vector<std::vector<unsigned char>> &send) const {
  return send;
}
void Comm::all_to_all(const void *send, const std::vector<std::size_t> &send_bytes, void *recv,
                      const std::vector<std::size_t> &) const {
  if (!send_bytes.empty() && send_bytes[0]) std::memcpy(recv, send, send_bytes[0]);
}
void Comm::exchange(const std::vector<int> &, const std::vector<std::vector<unsigned char>> &, const std::vector<int> &,
                    std::vector<std::vector<unsigned char>> &) const {}
void Comm::broadcast(std::vector<unsigned char> &) const {}

#endif

void Comm::agree(const Error *mine) const {
  if (!parallel()) {
    if (mine) throw *mine;
    return;
  }
  if (!any(mine != nullptr)) return;
  // the lowest rank with an error speaks for all (errors are rare: gathering everyone's is simple)
  const std::vector<int> who = all_gather(std::vector<int>{mine ? rank_ : size_});
  int first = size_;
  for (int r : who) first = std::min(first, r);
  std::vector<unsigned char> text;
  if (rank_ == first) {
    const std::string parts = mine->message() + '\0' + mine->place().file + '\0' + std::to_string(mine->place().line) +
                              '\0' + std::to_string(mine->place().column) + '\0' + mine->key();
    text.assign(parts.begin(), parts.end());
  }
  std::vector<std::string> fields(1);
  for (unsigned char c : all_gather(text)) {
    if (c == '\0') fields.emplace_back();
    else fields.back() += static_cast<char>(c);
  }
  fields.resize(5);
  SourcePlace place{fields[1]};
  place.line = fields[2].empty() ? 0 : std::stoi(fields[2]);
  place.column = fields[3].empty() ? 0 : std::stoi(fields[3]);
  throw Error(fields[0], place, fields[4]);
}

}  // namespace tribo
