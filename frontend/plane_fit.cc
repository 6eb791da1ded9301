// Plane fits in a batch: per pixel a trig-free 3x3 eigen-decomposition and the plane's normal, in
// straight-line float code (selects instead of branches) that the compiler vectorizes across
// pixels. Built with -fno-math-errno -fno-trapping-math (frontend/CMakeLists.txt): square roots
// and divisions may then run on every lane, the selects pick the lanes' results.
#include "frontend/plane_fit.h"

#include <cmath>

#include "frontend/vector_clones.h"

namespace tofslam::frontend {
namespace {

struct Sym3 {
  float a00, a01, a02, a11, a12, a22;
};

inline Sym3 Square(const Sym3 &s) {  // s * s, symmetric
  return {
      s.a00 * s.a00 + s.a01 * s.a01 + s.a02 * s.a02, s.a00 * s.a01 + s.a01 * s.a11 + s.a02 * s.a12,
      s.a00 * s.a02 + s.a01 * s.a12 + s.a02 * s.a22, s.a01 * s.a01 + s.a11 * s.a11 + s.a12 * s.a12,
      s.a01 * s.a02 + s.a11 * s.a12 + s.a12 * s.a22, s.a02 * s.a02 + s.a12 * s.a12 + s.a22 * s.a22};
}

inline float Quadratic(const Sym3 &s, float x, float y, float z) {  // v^T S v
  return s.a00 * x * x + s.a11 * y * y + s.a22 * z * z +
         2.0f * (s.a01 * x * y + s.a02 * x * z + s.a12 * y * z);
}

inline float Bilinear(const Sym3 &s, float x, float y, float z, float u, float v, float w) {
  return x * (s.a00 * u + s.a01 * v + s.a02 * w) + y * (s.a01 * u + s.a11 * v + s.a12 * w) +
         z * (s.a02 * u + s.a12 * v + s.a22 * w);
}

// Raw views of the batch and the result, so that the compiler sees the arrays do not alias.
struct In {
  const float *__restrict c00,
      *__restrict c01, *__restrict c02, *__restrict c11,
                                            *__restrict c12,
                                                *__restrict c22,
                                                    *__restrict mx,
                                                        *__restrict my,
                                                            *__restrict mz,
                                                                *__restrict px,
                                                                    *__restrict py,
                                                                        *__restrict pz,
                                                                            *__restrict count;
};
struct Out {
  float *__restrict nx, *__restrict ny, *__restrict nz, *__restrict offset_m;
  uint8_t *__restrict valid;
};

// One pixel's plane; every step computed, the outcome chosen by selects.
[[gnu::always_inline]] inline void FitOne(In b, size_t i, bool line_of_sight, Out r) {
  const Sym3 A{b.c00[i], b.c01[i], b.c02[i], b.c11[i], b.c12[i], b.c22[i]};
  // Adjugate (symmetric for symmetric A), over its trace so that its powers stay bounded.
  Sym3 B{A.a11 * A.a22 - A.a12 * A.a12, A.a02 * A.a12 - A.a01 * A.a22,
         A.a01 * A.a12 - A.a02 * A.a11, A.a00 * A.a22 - A.a02 * A.a02,
         A.a01 * A.a02 - A.a00 * A.a12, A.a00 * A.a11 - A.a01 * A.a01};
  const float trace = B.a00 + B.a11 + B.a22;
  const float inv_trace = trace > 0.0f ? 1.0f / trace : 0.0f;
  B = {B.a00 * inv_trace, B.a01 * inv_trace, B.a02 * inv_trace,
       B.a11 * inv_trace, B.a12 * inv_trace, B.a22 * inv_trace};
  const Sym3 P = Square(Square(Square(B)));  // B^8, ~ e0 e0^T
  // Its largest column, times B once more.
  const float s0 = P.a00 * P.a00 + P.a01 * P.a01 + P.a02 * P.a02;
  const float s1 = P.a01 * P.a01 + P.a11 * P.a11 + P.a12 * P.a12;
  const float s2 = P.a02 * P.a02 + P.a12 * P.a12 + P.a22 * P.a22;
  const bool k0 = (s0 >= s1) & (s0 >= s2), k1 = !k0 & (s1 >= s2);
  const float qx = k0 ? P.a00 : (k1 ? P.a01 : P.a02);
  const float qy = k0 ? P.a01 : (k1 ? P.a11 : P.a12);
  const float qz = k0 ? P.a02 : (k1 ? P.a12 : P.a22);
  float nx = B.a00 * qx + B.a01 * qy + B.a02 * qz;
  float ny = B.a01 * qx + B.a11 * qy + B.a12 * qz;
  float nz = B.a02 * qx + B.a12 * qy + B.a22 * qz;
  const float inv_n = 1.0f / std::sqrt(nx * nx + ny * ny + nz * nz);
  nx *= inv_n, ny *= inv_n, nz *= inv_n;
  const float ev0 = Quadratic(A, nx, ny, nz);
  // An orthonormal basis (a, b) of the plane orthogonal to n: a = n x (the axis least along n).
  const float ax_ = std::abs(nx), ay_ = std::abs(ny), az_ = std::abs(nz);
  const bool ex = (ax_ <= ay_) & (ax_ <= az_), ey = !ex & (ay_ <= az_);
  float ax = ex ? 0.0f : (ey ? -nz : ny);
  float ay = ex ? nz : (ey ? 0.0f : -nx);
  float az = ex ? -ny : (ey ? nx : 0.0f);
  const float inv_a = 1.0f / std::sqrt(ax * ax + ay * ay + az * az);
  ax *= inv_a, ay *= inv_a, az *= inv_a;
  const float bx = ny * az - nz * ay, by = nz * ax - nx * az, bz = nx * ay - ny * ax;
  // A's 2x2 block in (a, b): its eigenvalues ev1 <= ev2, and the eigenvector of ev2.
  const float m00 = Quadratic(A, ax, ay, az), m11 = Quadratic(A, bx, by, bz);
  const float m01 = Bilinear(A, ax, ay, az, bx, by, bz);
  const float mid = 0.5f * (m00 + m11);
  const float half = std::sqrt(0.25f * (m00 - m11) * (m00 - m11) + m01 * m01);
  const float ev1 = mid - half, ev2 = mid + half;
  const bool first = m01 * m01 + (ev2 - m00) * (ev2 - m00) >= (ev2 - m11) * (ev2 - m11) + m01 * m01;
  float w0 = first ? m01 : ev2 - m11, w1 = first ? ev2 - m00 : m01;
  const float w2 = w0 * w0 + w1 * w1;
  w0 = w2 > 0.0f ? w0 / std::sqrt(w2) : 1.0f;  // isotropic block: any direction
  w1 = w2 > 0.0f ? w1 / std::sqrt(w2) : 0.0f;
  const float e2x = w0 * ax + w1 * bx, e2y = w0 * ay + w1 * by, e2z = w0 * az + w1 * bz;
  const float e1x = e2y * nz - e2z * ny, e1y = e2z * nx - e2x * nz, e1z = e2x * ny - e2y * nx;
  // The middle eigenvalue must be clearly non-zero: the points span a surface, not a line.
  const bool plane = (b.count[i] >= 5.0f) & (ev1 > 1e-10f) & (ev1 > 4.0f * ev0) & (trace > 0.0f);
  // Range noise moves the points along their rays (direction u), not along the normal, so the
  // covariance is cov = A + s u u^T with A the noise-free spread (A n = 0). The smallest
  // eigenvector of cov is then tilted away from the surface normal, by about
  // s (u.n) (u.e_k) / ev_k towards each in-plane axis e_k: a bias that grows with the noise and
  // the incidence angle, and shrinks with the window's extent. The errors-in-variables fit
  // removes it: (cov - s u u^T) n = 0 gives n ∝ cov^-1 u.
  const float inv_p = 1.0f / std::sqrt(b.px[i] * b.px[i] + b.py[i] * b.py[i] + b.pz[i] * b.pz[i]);
  const float ux = b.px[i] * inv_p, uy = b.py[i] * inv_p, uz = b.pz[i] * inv_p;
  const float floor0 = 1e-6f * ev1;
  const float g0 = (nx * ux + ny * uy + nz * uz) / (ev0 > floor0 ? ev0 : floor0);
  const float g1 = (e1x * ux + e1y * uy + e1z * uz) / ev1;
  const float g2 = (e2x * ux + e2y * uy + e2z * uz) / ev2;
  float cx = g0 * nx + g1 * e1x + g2 * e2x, cy = g0 * ny + g1 * e1y + g2 * e2y,
        cz = g0 * nz + g1 * e1z + g2 * e2z;
  const float inv_c = 1.0f / std::sqrt(cx * cx + cy * cy + cz * cz);
  cx *= inv_c, cy *= inv_c, cz *= inv_c;
  const float un = nx * ux + ny * uy + nz * uz;  // not at grazing incidence: cov^-1 u loses n
  const float agree = cx * nx + cy * ny + cz * nz;
  const bool correct = line_of_sight & (std::abs(un) > 0.2f) & (std::abs(agree) > 0.9f);
  nx = correct ? cx : nx, ny = correct ? cy : ny, nz = correct ? cz : nz;
  const float offset = -(nx * b.mx[i] + ny * b.my[i] + nz * b.mz[i]);  // the point is the origin
  r.nx[i] = nx, r.ny[i] = ny, r.nz[i] = nz, r.offset_m[i] = offset;
  const float check = nx + ny + nz + offset;  // NaN or inf when anything failed
  r.valid[i] = plane & (check - check == 0.0f);
}

}  // namespace

void PlaneFitBatch::Resize(size_t n) {
  for (auto *v : {&c00, &c01, &c02, &c11, &c12, &c22, &mx, &my, &mz, &px, &py, &pz, &count})
    v->assign(n, 0.0f);
}

void PlaneFitBatch::Set(size_t i, const WindowMoments &m, const Eigen::Vector3f &point) {
  c00[i] = static_cast<float>(m.cov(0, 0)), c01[i] = static_cast<float>(m.cov(0, 1));
  c02[i] = static_cast<float>(m.cov(0, 2)), c11[i] = static_cast<float>(m.cov(1, 1));
  c12[i] = static_cast<float>(m.cov(1, 2)), c22[i] = static_cast<float>(m.cov(2, 2));
  mx[i] = static_cast<float>(m.mean_from_c.x()), my[i] = static_cast<float>(m.mean_from_c.y());
  mz[i] = static_cast<float>(m.mean_from_c.z());
  px[i] = point.x(), py[i] = point.y(), pz[i] = point.z();
  count[i] = static_cast<float>(m.n);
}

TOFSLAM_VECTOR_CLONES
void FitPlanes(const PlaneFitBatch &batch, bool line_of_sight, PlaneFitResult *result) {
  const size_t n = batch.size();
  for (auto *v : {&result->nx, &result->ny, &result->nz, &result->offset_m}) v->resize(n);
  result->valid.resize(n);
  const In in{batch.c00.data(),  batch.c01.data(), batch.c02.data(), batch.c11.data(),
              batch.c12.data(),  batch.c22.data(), batch.mx.data(),  batch.my.data(),
              batch.mz.data(),   batch.px.data(),  batch.py.data(),  batch.pz.data(),
              batch.count.data()};
  const Out out{result->nx.data(), result->ny.data(), result->nz.data(), result->offset_m.data(),
                result->valid.data()};
  // Two loops, so that neither has a branch; ivdep: the outputs alias no input.
  if (line_of_sight) {
#pragma GCC ivdep
    for (size_t i = 0; i < n; ++i) FitOne(in, i, true, out);
  } else {
#pragma GCC ivdep
    for (size_t i = 0; i < n; ++i) FitOne(in, i, false, out);
  }
}

}  // namespace tofslam::frontend
