#include "sensors/sim/textures.h"

#include <algorithm>
#include <cmath>

#include "sensors/sim/sim_random.h"

namespace tofslam::sim {

namespace {

float Hash01(int64_t x, int64_t y, uint64_t seed) {
  return static_cast<float>(HashInts(static_cast<uint64_t>(x), static_cast<uint64_t>(y), seed) >>
                            40) *
         (1.0f / 16777216.0f);
}

float Luminance(const Eigen::Vector3f& c) {
  return 0.2126f * c.x() + 0.7152f * c.y() + 0.0722f * c.z();
}

Eigen::Vector3f Mix(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float w) {
  return a + (b - a) * w;
}

// Two octaves of value noise.
float Fbm(double x, double y, uint64_t seed) {
  return 0.65f * ValueNoise(x, y, seed) +
         0.35f * ValueNoise(2.03 * x + 17.1, 2.03 * y + 5.3, seed + 1);
}

Eigen::Vector3f Bricks(const Material& m, double u, double v) {
  const double bh = m.scale_m, bw = 2.0 * m.scale_m, mortar = 0.08 * m.scale_m;
  const double row = std::floor(v / bh);
  const double shift = (static_cast<int64_t>(row) & 1) ? 0.5 * bw : 0.0;
  const double col = std::floor((u + shift) / bw);
  const double fu = u + shift - col * bw, fv = v - row * bh;
  if (fu < mortar || fv < mortar) return m.color_b;
  const float k =
      0.8f + 0.35f * Hash01(static_cast<int64_t>(col), static_cast<int64_t>(row), m.layout_seed);
  const float grain = 0.9f + 0.2f * ValueNoise(u * 40.0, v * 40.0, m.layout_seed + 7);
  return m.color_a * (k * grain);
}

Eigen::Vector3f Tiles(const Material& m, double u, double v) {
  const double cu = std::floor(u / m.scale_m), cv = std::floor(v / m.scale_m);
  const double fu = u - cu * m.scale_m, fv = v - cv * m.scale_m;
  const double grout = 0.04 * m.scale_m;
  if (fu < grout || fv < grout) return m.color_b;
  const float k =
      0.9f + 0.2f * Hash01(static_cast<int64_t>(cu), static_cast<int64_t>(cv), m.layout_seed);
  return m.color_a * k;
}

// Posters: in every 2.5 m cell along u, maybe one rectangle of coloured blocks on a noisy wall.
Eigen::Vector3f Poster(const Material& m, double u, double v) {
  const double cell = 2.5;
  const int64_t c = static_cast<int64_t>(std::floor(u / cell));
  const uint64_t h = HashInts(static_cast<uint64_t>(c), 99, m.layout_seed);
  const Eigen::Vector3f wall =
      Mix(m.color_a, m.color_a * 0.85f, ValueNoise(u * 3.0, v * 3.0, m.layout_seed + 3));
  if ((h & 3) == 0) return wall;  // a quarter of the cells stay bare
  const double w = 0.5 + 0.4 * ((h >> 8) & 255) / 255.0;
  const double ht = 0.5 + 0.4 * ((h >> 16) & 255) / 255.0;
  const double u0 = c * cell + 0.3 + (cell - 0.6 - w) * ((h >> 24) & 255) / 255.0;
  const double v0 = 0.75 + 0.4 * ((h >> 32) & 255) / 255.0;
  if (u < u0 || u > u0 + w || v < v0 || v > v0 + ht) return wall;
  const double bu = (u - u0) / w, bv = (v - v0) / ht;
  if (bu < 0.04 || bu > 0.96 || bv < 0.04 || bv > 0.96) return Eigen::Vector3f(0.95f, 0.95f, 0.93f);
  const int64_t gx = static_cast<int64_t>(bu * 6), gy = static_cast<int64_t>(bv * 5);
  const uint64_t g = HashInts(static_cast<uint64_t>(gx), static_cast<uint64_t>(gy), h);
  return Eigen::Vector3f(0.1f + 0.85f * ((g >> 8) & 255) / 255.0f,
                         0.1f + 0.85f * ((g >> 16) & 255) / 255.0f,
                         0.1f + 0.85f * ((g >> 24) & 255) / 255.0f);
}

Eigen::Vector3f Checker(const Material& m, double u, double v) {
  const double x = u - m.checker_margin_m, y = v - m.checker_margin_m;
  if (x < 0 || y < 0) return m.color_a;
  const int64_t i = static_cast<int64_t>(std::floor(x / m.scale_m));
  const int64_t j = static_cast<int64_t>(std::floor(y / m.scale_m));
  if (m.checker_cols > 0 && (i >= m.checker_cols || j >= m.checker_rows)) return m.color_a;
  return ((i + j) & 1) ? m.color_a : m.color_b;  // square (0, 0) is dark
}

Eigen::Vector3f TagColor(const Material& m, double s, double t) {
  const int n = m.tag_bitmap_size;
  if (n <= 0) return m.color_a;
  const int x = std::clamp(static_cast<int>(s * n), 0, n - 1);
  const int y = std::clamp(static_cast<int>(t * n), 0, n - 1);
  return m.tag_bitmap[static_cast<size_t>(y) * n + x] > 127 ? m.color_a : m.color_b;
}

}  // namespace

float ValueNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const float tx = static_cast<float>(x - fx), ty = static_cast<float>(y - fy);
  const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const float a = Hash01(ix, iy, seed), b = Hash01(ix + 1, iy, seed);
  const float c = Hash01(ix, iy + 1, seed), d = Hash01(ix + 1, iy + 1, seed);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

Texel ShadeMaterial(const Material& m, double u, double v, double s, double t) {
  Texel out;
  switch (m.texture) {
    case TextureType::kPlain:
      out.rgb = m.color_a;
      break;
    case TextureType::kNoise:
      out.rgb = Mix(m.color_a, m.color_b, Fbm(u / m.scale_m, v / m.scale_m, m.layout_seed));
      break;
    case TextureType::kBricks:
      out.rgb = Bricks(m, u, v);
      break;
    case TextureType::kStripes:
      out.rgb = (static_cast<int64_t>(std::floor(u / m.scale_m)) & 1) ? m.color_b : m.color_a;
      break;
    case TextureType::kPoster:
      out.rgb = Poster(m, u, v);
      break;
    case TextureType::kChecker:
      out.rgb = Checker(m, u, v);
      break;
    case TextureType::kTiles:
      out.rgb = Tiles(m, u, v);
      break;
    case TextureType::kTag:
      out.rgb = TagColor(m, s, t);
      break;
  }
  out.rgb = out.rgb.cwiseMax(0.0f).cwiseMin(1.0f);
  out.nir = m.nir_reflectivity >= 0 ? static_cast<float>(m.nir_reflectivity)
                                    : 0.05f + 0.9f * Luminance(out.rgb);
  return out;
}

}  // namespace tofslam::sim
