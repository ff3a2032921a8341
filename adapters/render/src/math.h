/* SPDX-License-Identifier: Apache-2.0 */
// math.h — the little linear algebra pnt-render needs: 3-vectors, RGB and
// 4x4 affine transforms (row-major, points as columns, like pbrt's).
#ifndef PNT_RENDER_MATH_H
#define PNT_RENDER_MATH_H

#include <cmath>

namespace pntr {

struct Vec3 {
  float x = 0, y = 0, z = 0;
  Vec3() = default;
  Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  float &operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3 operator*(float s, Vec3 a) { return a * s; }
inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(Vec3 a) {
  float l = length(a);
  return l > 0 ? a * (1.0f / l) : a;
}

struct Rgb {
  float r = 0, g = 0, b = 0;
  Rgb() = default;
  Rgb(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}
  explicit Rgb(float v) : r(v), g(v), b(v) {}
  float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
  float &operator[](int i) { return i == 0 ? r : (i == 1 ? g : b); }
};
inline Rgb operator+(Rgb a, Rgb b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }
inline Rgb operator*(Rgb a, Rgb b) { return {a.r * b.r, a.g * b.g, a.b * b.b}; }
inline Rgb operator*(Rgb a, float s) { return {a.r * s, a.g * s, a.b * s}; }
inline Rgb operator*(float s, Rgb a) { return a * s; }
inline float luminance(Rgb c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

// 4x4 matrix, m[row][col]; transforms points p' = M p (w = 1).
struct Mat4 {
  float m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  Vec3 point(Vec3 p) const {
    return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
            m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
  }
  Vec3 vector(Vec3 v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
};

inline Mat4 operator*(const Mat4 &a, const Mat4 &b) {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += double(a.m[i][k]) * double(b.m[k][j]);
      r.m[i][j] = float(s);
    }
  return r;
}

// General inverse by Gauss-Jordan with partial pivoting (double precision).
// Returns false for a singular matrix.
inline bool invert(const Mat4 &a, Mat4 *out) {
  double t[4][8];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 8; ++j)
      t[i][j] = j < 4 ? double(a.m[i][j]) : (j - 4 == i ? 1.0 : 0.0);
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(t[r][c]) > std::fabs(t[p][c])) p = r;
    if (!(std::fabs(t[p][c]) > 1e-12)) return false;
    if (p != c)
      for (int j = 0; j < 8; ++j) { double x = t[p][j]; t[p][j] = t[c][j]; t[c][j] = x; }
    double inv = 1.0 / t[c][c];
    for (int j = 0; j < 8; ++j) t[c][j] *= inv;
    for (int r = 0; r < 4; ++r)
      if (r != c) {
        double f = t[r][c];
        for (int j = 0; j < 8; ++j) t[r][j] -= f * t[c][j];
      }
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out->m[i][j] = float(t[i][j + 4]);
  return true;
}

inline Mat4 translate(Vec3 d) {
  Mat4 r;
  r.m[0][3] = d.x; r.m[1][3] = d.y; r.m[2][3] = d.z;
  return r;
}
inline Mat4 scale(Vec3 s) {
  Mat4 r;
  r.m[0][0] = s.x; r.m[1][1] = s.y; r.m[2][2] = s.z;
  return r;
}
// Rotation by `degrees` about `axis` (right-hand rule, as pbrt's Rotate).
inline Mat4 rotate(float degrees, Vec3 axis) {
  Vec3 a = normalize(axis);
  double th = double(degrees) * 3.14159265358979323846 / 180.0;
  float s = float(std::sin(th)), c = float(std::cos(th));
  Mat4 r;
  r.m[0][0] = a.x * a.x + (1 - a.x * a.x) * c;
  r.m[0][1] = a.x * a.y * (1 - c) - a.z * s;
  r.m[0][2] = a.x * a.z * (1 - c) + a.y * s;
  r.m[1][0] = a.x * a.y * (1 - c) + a.z * s;
  r.m[1][1] = a.y * a.y + (1 - a.y * a.y) * c;
  r.m[1][2] = a.y * a.z * (1 - c) - a.x * s;
  r.m[2][0] = a.x * a.z * (1 - c) - a.y * s;
  r.m[2][1] = a.y * a.z * (1 - c) + a.x * s;
  r.m[2][2] = a.z * a.z + (1 - a.z * a.z) * c;
  return r;
}
// pbrt's LookAt: the camera-from-world matrix of a left-handed camera space
// (x right, y up, z forward). Returns false for degenerate input.
inline bool look_at(Vec3 eye, Vec3 target, Vec3 up, Mat4 *camera_from_world) {
  Vec3 dir = normalize(target - eye);
  Vec3 right = cross(normalize(up), dir);
  if (!(length(right) > 1e-6f) || !(length(dir) > 0)) return false;
  right = normalize(right);
  Vec3 new_up = cross(dir, right);
  Mat4 world_from_camera;
  for (int i = 0; i < 3; ++i) {
    world_from_camera.m[i][0] = right[i];
    world_from_camera.m[i][1] = new_up[i];
    world_from_camera.m[i][2] = dir[i];
    world_from_camera.m[i][3] = eye[i];
  }
  return invert(world_from_camera, camera_from_world);
}

}  // namespace pntr

#endif
