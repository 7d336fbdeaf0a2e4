#include "field/face_field.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/parallel.hpp"

namespace tribo {
namespace {

constexpr double kPi = std::numbers::pi;

// Along the face's normal, t from the face (0) to the opposite face (L): the
// mode's profile Z (Z(0) = 1) and dZ/dt, written with exponentials so that large
// kappa L does not overflow. Opposite face grounded: sinh(k(L-t))/sinh(kL);
// insulating: cosh(k(L-t))/cosh(kL).
void profile(double kappa, double t, double L, bool opposite_grounded, double &z, double &dz) {
  if (kappa == 0) {
    z = opposite_grounded ? 1 - t / L : 1.0;
    dz = opposite_grounded ? -1 / L : 0.0;
    return;
  }
  const double s = opposite_grounded ? -1.0 : 1.0;
  const double decay = std::exp(-kappa * t), far = std::exp(-2 * kappa * (L - t)), whole = std::exp(-2 * kappa * L);
  z = decay * (1 + s * far) / (1 + s * whole);
  dz = -kappa * decay * (1 - s * far) / (1 + s * whole);
}

}  // namespace

// X(s) and dX/ds of one mode across the face
double UnitFaceField::Transverse::shape(const Mode &m, double s, double &slope) const {
  const double k = m.kappa;
  if (k == 0) {
    slope = 0;
    return 1.0;
  }
  if (lo == FaceCondition::Insulating) {  // cos((m + 1/2) pi s / L): zero at the grounded far side
    slope = -k * std::sin(k * s);
    return std::cos(k * s);
  }
  slope = k * std::cos(k * s);  // sin: zero at a grounded low side
  return std::sin(k * s);
}

UnitFaceField::UnitFaceField(const BoxFaces &box, int axis, int side, int nodes_longest, int modes)
    : box_(box), axis_(axis), side_(side) {
  if (box.face[axis][side] == FaceCondition::Periodic)
    throw std::invalid_argument("an electrode cannot sit on a periodic face");
  // the expansion of 1 V across the face in each transverse axis' eigenfunctions
  for (int t = 0, a = 0; a < 3; ++a) {
    if (a == axis) continue;
    Transverse &tr = across_[t++];
    tr.axis = a;
    tr.lo = box.face[a][0];
    tr.hi = box.face[a][1];
    tr.length = box.size[a];
    const double L = tr.length;
    const bool glo = tr.lo == FaceCondition::Grounded, ghi = tr.hi == FaceCondition::Grounded;
    if (tr.lo == FaceCondition::Periodic || (!glo && !ghi)) {
      tr.modes.push_back({1.0, 0.0});  // the face's potential is uniform along this axis
    } else if (glo && ghi) {
      for (int m = 1; m <= modes; m += 2) tr.modes.push_back({4 / (m * kPi), m * kPi / L});
    } else {
      for (int m = 0; m < modes / 2; ++m) {
        const double k = (m + 0.5) * kPi;
        // grounded low side: sin(k s / L), coefficient 2 / k; grounded high side: cos, 2 (-1)^m / k
        tr.modes.push_back({(glo ? 2.0 : 2.0 * (m % 2 ? -1 : 1)) / k, k / L});
      }
    }
  }
  uniform_ = across_[0].modes.size() == 1 && across_[1].modes.size() == 1;

  // the table: a grid over the box, fine only along the axes where the field varies
  const double longest = std::max({box.size.x, box.size.y, box.size.z});
  for (int k = 0; k < 3; ++k) {
    const bool varies = uniform_ ? false : (k == axis || across_[k == across_[0].axis ? 0 : 1].modes.size() > 1);
    n_[k] = varies ? std::max(9, static_cast<int>(std::ceil((nodes_longest - 1) * box.size[k] / longest)) + 1) : 2;
    step_[k] = box.size[k] / (n_[k] - 1);
  }
  const std::size_t total = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  phi_.resize(total);
  e_.resize(total);
  build_table();
}

// The series at every node, a layer of constant normal coordinate at a time:
// with A(ma, mb) = c_a c_b Z(kappa, t), the sum over modes is the matrix product X_a A X_b^T.
void UnitFaceField::build_table() {
  const Transverse &A = across_[0], &B = across_[1];
  const std::size_t ma = A.modes.size(), mb = B.modes.size();
  const int na = n_[A.axis], nb = n_[B.axis], nn = n_[axis_];
  auto shapes = [&](const Transverse &tr, int n, std::vector<double> &x, std::vector<double> &dx) {
    x.resize(static_cast<std::size_t>(n) * tr.modes.size());
    dx.resize(x.size());
    for (int i = 0; i < n; ++i)
      for (std::size_t m = 0; m < tr.modes.size(); ++m) {
        const std::size_t at = static_cast<std::size_t>(i) * tr.modes.size() + m;
        x[at] = tr.shape(tr.modes[m], i * step_[tr.axis], dx[at]);
      }
  };
  std::vector<double> xa, dxa, xb, dxb;
  shapes(A, na, xa, dxa);
  shapes(B, nb, xb, dxb);
  const double L = box_.size[axis_];
  const bool opposite_grounded = box_.face[axis_][1 - side_] == FaceCondition::Grounded;
  const double normal_sign = side_ == 0 ? 1.0 : -1.0;
  auto node = [&](int ia, int ib, int in) {
    int c[3];
    c[A.axis] = ia;
    c[B.axis] = ib;
    c[axis_] = in;
    return (static_cast<std::size_t>(c[2]) * n_[1] + c[1]) * n_[0] + c[0];
  };
  for_each_index(nn, [&](std::int64_t layer) {
    const double s = static_cast<double>(layer) * step_[axis_];
    const double t = side_ == 0 ? s : L - s;
    std::vector<double> az(ma * mb), adz(ma * mb);
    for (std::size_t i = 0; i < ma; ++i)
      for (std::size_t j = 0; j < mb; ++j) {
        double z, dz;
        profile(std::hypot(A.modes[i].kappa, B.modes[j].kappa), t, L, opposite_grounded, z, dz);
        const double c = A.modes[i].coefficient * B.modes[j].coefficient;
        az[i * mb + j] = c * z;
        adz[i * mb + j] = c * dz * normal_sign;
      }
    std::vector<double> t1(mb), t2(mb), t3(mb);
    for (int ia = 0; ia < na; ++ia) {
      std::fill(t1.begin(), t1.end(), 0.0);
      std::fill(t2.begin(), t2.end(), 0.0);
      std::fill(t3.begin(), t3.end(), 0.0);
      for (std::size_t i = 0; i < ma; ++i) {
        const double x = xa[static_cast<std::size_t>(ia) * ma + i], dx = dxa[static_cast<std::size_t>(ia) * ma + i];
        for (std::size_t j = 0; j < mb; ++j) {
          t1[j] += x * az[i * mb + j];
          t2[j] += dx * az[i * mb + j];
          t3[j] += x * adz[i * mb + j];
        }
      }
      for (int ib = 0; ib < nb; ++ib) {
        double p = 0, ea = 0, eb = 0, en = 0;
        for (std::size_t j = 0; j < mb; ++j) {
          const double x = xb[static_cast<std::size_t>(ib) * mb + j], dx = dxb[static_cast<std::size_t>(ib) * mb + j];
          p += t1[j] * x;
          eb -= t1[j] * dx;
          ea -= t2[j] * x;
          en -= t3[j] * x;
        }
        const std::size_t at = node(ia, ib, static_cast<int>(layer));
        phi_[at] = p;
        Vec3 e;
        e[A.axis] = ea;
        e[B.axis] = eb;
        e[axis_] = en;
        e_[at] = e;
      }
    }
  });
}

void UnitFaceField::evaluate(const Vec3 &x, double &phi, Vec3 &e) const {
  const double L = box_.size[axis_];
  const double s = std::clamp(x[axis_] - box_.origin[axis_], 0.0, L);
  const double t = side_ == 0 ? s : L - s;
  const double normal_sign = side_ == 0 ? 1.0 : -1.0;  // ds/dt
  const bool opposite_grounded = box_.face[axis_][1 - side_] == FaceCondition::Grounded;
  const Transverse &A = across_[0], &B = across_[1];
  const double sa = std::clamp(x[A.axis] - box_.origin[A.axis], 0.0, A.length);
  const double sb = std::clamp(x[B.axis] - box_.origin[B.axis], 0.0, B.length);
  std::vector<double> xb(B.modes.size()), dxb(B.modes.size());
  for (std::size_t m = 0; m < B.modes.size(); ++m) xb[m] = B.shape(B.modes[m], sb, dxb[m]);
  double p = 0, ea = 0, eb = 0, en = 0;
  for (const auto &ma : A.modes) {
    double dxa;
    const double xa = A.shape(ma, sa, dxa);
    for (std::size_t m = 0; m < B.modes.size(); ++m) {
      const auto &mb = B.modes[m];
      double z, dz;
      profile(std::hypot(ma.kappa, mb.kappa), t, L, opposite_grounded, z, dz);
      const double c = ma.coefficient * mb.coefficient;
      p += c * xa * xb[m] * z;
      ea -= c * dxa * xb[m] * z;
      eb -= c * xa * dxb[m] * z;
      en -= c * xa * xb[m] * dz * normal_sign;
    }
  }
  phi = p;
  e = Vec3{};
  e[A.axis] = ea;
  e[B.axis] = eb;
  e[axis_] = en;
}

// fn(node index, weight) over the 8 nodes around x (trilinear)
template <typename Fn>
void UnitFaceField::interpolate(const Vec3 &x, Fn &&fn) const {
  int i0[3];
  double f[3];
  for (int k = 0; k < 3; ++k) {
    const double u = std::clamp((x[k] - box_.origin[k]) / step_[k], 0.0, static_cast<double>(n_[k] - 1));
    i0[k] = std::min(static_cast<int>(u), n_[k] - 2);
    f[k] = u - i0[k];
  }
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a) {
        const double w = (a ? f[0] : 1 - f[0]) * (b ? f[1] : 1 - f[1]) * (c ? f[2] : 1 - f[2]);
        fn((static_cast<std::size_t>(i0[2] + c) * n_[1] + (i0[1] + b)) * n_[0] + (i0[0] + a), w);
      }
}

double UnitFaceField::potential(const Vec3 &x) const {
  double p = 0;
  interpolate(x, [&](std::size_t node, double w) { p += w * phi_[node]; });
  return p;
}

Vec3 UnitFaceField::field(const Vec3 &x) const {
  if (uniform_) return e_[0];
  Vec3 e;
  interpolate(x, [&](std::size_t node, double w) { e += w * e_[node]; });
  return e;
}

}  // namespace tribo
