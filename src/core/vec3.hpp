// A 3-vector of doubles with the few operations the DEM kernels need.
#pragma once
#include <cmath>

namespace tribo {

struct Vec3 {
  double x = 0, y = 0, z = 0;

  constexpr Vec3 &operator+=(const Vec3 &o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3 &operator-=(const Vec3 &o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3 &operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  constexpr double &operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
  constexpr double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
};

constexpr Vec3 operator+(Vec3 a, const Vec3 &b) { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3 &b) { return a -= b; }
constexpr Vec3 operator-(const Vec3 &a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
constexpr double dot(const Vec3 &a, const Vec3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3 &a, const Vec3 &b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double norm2(const Vec3 &a) { return dot(a, a); }
inline double norm(const Vec3 &a) { return std::sqrt(dot(a, a)); }

}  // namespace tribo

namespace tribo {

// A symmetric 3 x 3 matrix: the gradient of a field that has no curl
// (the field of charges), d E_a / d x_b.
struct Sym3 {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;

  constexpr Sym3 &operator+=(const Sym3 &o) {
    xx += o.xx; yy += o.yy; zz += o.zz; xy += o.xy; xz += o.xz; yz += o.yz;
    return *this;
  }
  constexpr Sym3 &operator-=(const Sym3 &o) {
    xx -= o.xx; yy -= o.yy; zz -= o.zz; xy -= o.xy; xz -= o.xz; yz -= o.yz;
    return *this;
  }
};

constexpr Sym3 operator-(Sym3 a, const Sym3 &b) { return a -= b; }
// (G u)_a = sum_b G_ab u_b: the change of the field per metre along u
constexpr Vec3 operator*(const Sym3 &g, const Vec3 &u) {
  return {g.xx * u.x + g.xy * u.y + g.xz * u.z, g.xy * u.x + g.yy * u.y + g.yz * u.z,
          g.xz * u.x + g.yz * u.y + g.zz * u.z};
}

}  // namespace tribo
