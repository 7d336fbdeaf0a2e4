// One axis of the mesh: periodic (FFT), or between faces where phi = 0 on
// both (DST-I) or phi = 0 below and dphi/dn = 0 above (DST-III), or open
// (Free: an FFT over twice the charges' reach, the half beyond them empty, so
// that the cyclic sum is the free-space one). The lattice of nodes lo + m h runs
// on past the faces as the odd (and even) images of the unknowns, so a stencil
// that crosses a face folds back onto them with a sign.
#pragma once
#include <cmath>
#include <numbers>

#include <fftw3.h>

namespace tribo {

enum class AxisKind { Periodic, DirichletBoth, DirichletLow, Free };

struct Axis {
  AxisKind kind = AxisKind::DirichletBoth;
  double lo = 0;      // coordinate of the low face at rest (m): the lattice index m = 0 sits there
  double length = 0;  // periodic: period; Dirichlet: distance between the faces (Neumann end for DirichletLow)
  int n = 0;          // unknowns
  int support = 0;    // free space: the unknowns the charges can reach (from m = 0, or from the face); else n
  bool reversed = false;  // DirichletLow with the conducting face at the high end: lo is that face, nodes at lo - m h
  double h = 0;
  // Lattice index m (node at lo + m h) to unknown index and sign; -1 for a node where phi = 0.
  int map(int m, double &sign) const {
    const int t = period();
    return map_in_period(((m % t) + t) % t, sign);
  }
  // The lattice repeats with this period (in nodes), images and signs included.
  int period() const {
    switch (kind) {
      case AxisKind::Periodic:
      case AxisKind::Free: return n;
      case AxisKind::DirichletBoth: return 2 * (n + 1);  // odd about both faces
      case AxisKind::DirichletLow: return 4 * n;  // odd about 0, even about n
    }
    return n;
  }
  // map() for m in [0, period()): a stencil's next node is the next m, with no remainder to take.
  int map_in_period(int m, double &sign) const {
    sign = 1;
    switch (kind) {
      case AxisKind::Periodic:
      case AxisKind::Free: return m;
      case AxisKind::DirichletBoth: {
        if (m == 0 || m == n + 1) return -1;
        if (m > n + 1) { m = 2 * (n + 1) - m; sign = -1; }
        return m - 1;
      }
      case AxisKind::DirichletLow: {
        if (m > 2 * n) { m = 4 * n - m; sign = -sign; }
        if (m == 0 || m == 2 * n) return -1;
        if (m > n) m = 2 * n - m;
        return m - 1;
      }
    }
    return -1;
  }
  // The unknown of lattice index start when the `count` nodes from it are unknowns start - 1, start, ...
  // (start, start + 1, ... without faces) with sign 1, as map_in_period() gives them off the faces and
  // within one period; else -1 (the stencil wraps, folds or meets a face: map them one by one).
  int plain_run(int start, int count) const {
    const int offset = fourier() ? 0 : 1;
    return start >= offset && start + count <= n + offset ? start - offset : -1;
  }
  // Wavenumber of spectral index k.
  double wavenumber(int k) const {
    switch (kind) {
      case AxisKind::Periodic:
      case AxisKind::Free: return 2 * std::numbers::pi * frequency(k) / (n * h);
      case AxisKind::DirichletBoth: return std::numbers::pi * (k + 1) / ((n + 1) * h);
      case AxisKind::DirichletLow: return std::numbers::pi * (k + 0.5) / (n * h);
    }
    return 0;
  }
  // Periodic and free: the frequency of halfcomplex index k (its cosine for k <= n / 2, else the sine of n - k).
  int frequency(int k) const { return k <= n / 2 ? k : n - k; }
  bool fourier() const { return kind == AxisKind::Periodic || kind == AxisKind::Free; }
  // FFTW normalisation of forward then inverse.
  double norm() const { return fourier() ? n : 2.0 * (kind == AxisKind::DirichletBoth ? n + 1 : n); }
  fftw_r2r_kind forward() const {
    return fourier() ? FFTW_R2HC : kind == AxisKind::DirichletBoth ? FFTW_RODFT00 : FFTW_RODFT01;
  }
  fftw_r2r_kind inverse() const {
    return fourier() ? FFTW_HC2R : kind == AxisKind::DirichletBoth ? FFTW_RODFT00 : FFTW_RODFT10;
  }
};

}  // namespace tribo
