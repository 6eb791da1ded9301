// Window moments of an organized cloud: summed-area tables, a min / max depth filter, and the
// one-by-one sums for windows across a depth jump.
#include "frontend/window_moments.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "frontend/vector_clones.h"
namespace tofslam::frontend {

TOFSLAM_VECTOR_CLONES
void BoxMoments(const std::vector<Eigen::Vector3f>& grid, const std::vector<uint8_t>& keep, int W,
                int H, int r, PlaneFitBatch* batch) {
  constexpr int kChannels = 10;  // 1, x, y, z, xx, xy, xz, yy, yz, zz
  // Table (padded pixel (a, b) -> entry b * TW + a, one plane per channel) of the sums over the
  // padded pixels [0, a) x [0, b); pixel (u, v) is padded pixel (u + r, v + r).
  const int TW = W + 2 * r + 1, TH = H + 2 * r + 1;
  const size_t plane = static_cast<size_t>(TW) * TH;
  std::vector<double> table(plane * kChannels, 0.0);
  for (int v = 0; v < H; ++v) {
    double row[kChannels] = {0};
    const size_t above = static_cast<size_t>(v + r) * TW, here = above + TW;
    for (int a = 1; a < TW; ++a) {
      const int u = a - 1 - r;
      if (u >= 0 && u < W && keep[static_cast<size_t>(v) * W + u]) {
        const Eigen::Vector3f& p = grid[static_cast<size_t>(v) * W + u];
        const double x = p.x(), y = p.y(), z = p.z();
        const double c[kChannels] = {1, x, y, z, x * x, x * y, x * z, y * y, y * z, z * z};
        for (int k = 0; k < kChannels; ++k) row[k] += c[k];
      }
      for (int k = 0; k < kChannels; ++k)
        table[k * plane + here + a] = table[k * plane + above + a] + row[k];
    }
  }
  for (int b = H + r + 1; b < TH; ++b)  // padded rows below the image: nothing more to add
    for (int k = 0; k < kChannels; ++k)
      std::copy_n(&table[k * plane + static_cast<size_t>(H + r) * TW], TW,
                  &table[k * plane + static_cast<size_t>(b) * TW]);
  batch->Resize(static_cast<size_t>(W) * H);
  const int d = 2 * r + 1;
  std::vector<double> s(kChannels * static_cast<size_t>(W));
  for (int v = 0; v < H; ++v) {
    // Window of pixel (u, v): padded [u, u + d) x [v, v + d).
    const size_t top = static_cast<size_t>(v) * TW, bottom = static_cast<size_t>(v + d) * TW;
    for (int k = 0; k < kChannels; ++k) {
      const double* t = &table[k * plane];
      double* out = &s[k * static_cast<size_t>(W)];
      for (int u = 0; u < W; ++u)
        out[u] = t[bottom + u + d] - t[bottom + u] - t[top + u + d] + t[top + u];
    }
    const double *n = &s[0], *sx = &s[W], *sy = &s[2 * W], *sz = &s[3 * W];
    const double *sxx = &s[4 * W], *sxy = &s[5 * W], *sxz = &s[6 * W], *syy = &s[7 * W],
                 *syz = &s[8 * W], *szz = &s[9 * W];
    const size_t row = static_cast<size_t>(v) * W;
    float *count = &batch->count[row], *c00 = &batch->c00[row], *c01 = &batch->c01[row],
          *c02 = &batch->c02[row], *c11 = &batch->c11[row], *c12 = &batch->c12[row],
          *c22 = &batch->c22[row], *dx = &batch->mx[row], *dy = &batch->my[row],
          *dz = &batch->mz[row];
    const Eigen::Vector3f* p = &grid[row];
#pragma GCC ivdep
    for (int u = 0; u < W; ++u) {
      const double inv = 1.0 / std::max(n[u], 1.0);  // no point: all sums are 0
      const double mx = sx[u] * inv, my = sy[u] * inv, mz = sz[u] * inv;
      count[u] = static_cast<float>(n[u]);
      c00[u] = static_cast<float>(sxx[u] * inv - mx * mx);
      c01[u] = static_cast<float>(sxy[u] * inv - mx * my);
      c02[u] = static_cast<float>(sxz[u] * inv - mx * mz);
      c11[u] = static_cast<float>(syy[u] * inv - my * my);
      c12[u] = static_cast<float>(syz[u] * inv - my * mz);
      c22[u] = static_cast<float>(szz[u] * inv - mz * mz);
      dx[u] = static_cast<float>(mx - p[u].x());
      dy[u] = static_cast<float>(my - p[u].y());
      dz[u] = static_cast<float>(mz - p[u].z());
    }
    for (int u = 0; u < W; ++u) {
      batch->px[row + u] = p[u].x(), batch->py[row + u] = p[u].y(), batch->pz[row + u] = p[u].z();
    }
  }
}

TOFSLAM_VECTOR_CLONES
void WindowDepthRange(const std::vector<float>& z, const std::vector<uint8_t>& keep, int W, int H,
                      int r, std::vector<float>* zmin, std::vector<float>* zmax) {
  const size_t n = static_cast<size_t>(W) * H;
  const float inf = std::numeric_limits<float>::infinity();
  // The kept depths, +inf / -inf elsewhere; then the min / max over [u - r, u + r] of each row
  // and over [v - r, v + r] of those, one window offset at a time (contiguous, so vectorized).
  std::vector<float> lo(n), hi(n);
#pragma GCC ivdep
  for (size_t i = 0; i < n; ++i) {
    lo[i] = keep[i] ? z[i] : inf;
    hi[i] = keep[i] ? z[i] : -inf;
  }
  std::vector<float> row_lo = lo, row_hi = hi;
  for (int v = 0; v < H; ++v) {
    const size_t row = static_cast<size_t>(v) * W;
    for (int d = 1; d <= r && d < W; ++d) {
      float *a = &row_lo[row], *b = &row_hi[row];
      const float *l = &lo[row], *h = &hi[row];
#pragma GCC ivdep
      for (int u = 0; u + d < W; ++u)  // the neighbour d to the right
        a[u] = std::min(a[u], l[u + d]), b[u] = std::max(b[u], h[u + d]);
#pragma GCC ivdep
      for (int u = 0; u + d < W; ++u)  // the neighbour d to the left
        a[u + d] = std::min(a[u + d], l[u]), b[u + d] = std::max(b[u + d], h[u]);
    }
  }
  *zmin = row_lo;
  *zmax = row_hi;
  for (int d = 1; d <= r && d < H; ++d) {
    for (int v = 0; v + d < H; ++v) {  // the row d below, and d above
      float *a = &(*zmin)[static_cast<size_t>(v) * W], *b = &(*zmax)[static_cast<size_t>(v) * W];
      float *a2 = a + static_cast<size_t>(d) * W, *b2 = b + static_cast<size_t>(d) * W;
      const float *l = &row_lo[static_cast<size_t>(v) * W],
                  *h = &row_hi[static_cast<size_t>(v) * W];
      const float *l2 = l + static_cast<size_t>(d) * W, *h2 = h + static_cast<size_t>(d) * W;
#pragma GCC ivdep
      for (int u = 0; u < W; ++u) {
        a[u] = std::min(a[u], l2[u]), b[u] = std::max(b[u], h2[u]);
        a2[u] = std::min(a2[u], l[u]), b2[u] = std::max(b2[u], h[u]);
      }
    }
  }
}

WindowMoments NeighbourMoments(const std::vector<Eigen::Vector3f>& grid,
                               const std::vector<uint8_t>& keep, const std::vector<float>& z, int W,
                               int H, int u, int v, int r, float jump) {
  const size_t i = static_cast<size_t>(v) * W + u;
  const Eigen::Vector3f c = grid[i];  // centre the sums on the point for precision
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
  WindowMoments m;
  for (int y = std::max(0, v - r); y <= std::min(H - 1, v + r); ++y) {
    for (int x = std::max(0, u - r); x <= std::min(W - 1, u + r); ++x) {
      const size_t j = static_cast<size_t>(y) * W + x;
      if (!keep[j] || std::abs(z[j] - z[i]) > jump) continue;
      const Eigen::Vector3d d = (grid[j] - c).cast<double>();
      s += d;
      ss.noalias() += d * d.transpose();
      ++m.n;
    }
  }
  if (m.n == 0) return m;
  m.mean_from_c = s / m.n;
  m.cov = ss / m.n - m.mean_from_c * m.mean_from_c.transpose();
  return m;
}

}  // namespace tofslam::frontend
