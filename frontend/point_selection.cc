// Normal-space sampling and voxel downsampling.
#include "frontend/point_selection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <tuple>
#include <unordered_map>

namespace tofslam::frontend {
namespace {

inline bool Finite(const Eigen::Vector3f& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

bool FinitePoint(const PointCloud& c, size_t i) {
  if (!Finite(c.points[i])) return false;
  if (c.has_normals() && !Finite(c.normals[i])) return false;
  return true;
}

// A normal's trilinear splat over the normal-space cells: its lower corner's cell index and the
// weights of the 8 corners (corner m = bits (x, y, z)).
struct NormalSplat {
  size_t cell = 0;
  float weight[8];
};

}  // namespace

std::string PointSelectionConfig::Validate() const {
  std::ostringstream e;
  if (budget < 1) e << "budget must be >= 1; ";
  if (bins_per_axis < 1 || bins_per_axis > 32) e << "bins_per_axis must be in [1, 32]; ";
  return e.str();
}

std::vector<int> NormalSpaceSample(const PointCloud& cloud, const PointSelectionConfig& config) {
  std::vector<int> out;
  if (!config.Validate().empty() || cloud.empty()) return out;
  std::mt19937 rng(config.seed);
  const int B = config.bins_per_axis;
  const bool normals = cloud.has_normals();
  std::vector<std::vector<int>> buckets(normals ? static_cast<size_t>(B) * B * B : 1);
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!FinitePoint(cloud, i)) continue;
    size_t b = 0;
    if (normals) {
      const Eigen::Vector3f& n = cloud.normals[i];
      auto bin = [B](float c) {
        return std::clamp(static_cast<int>((c + 1.0f) * 0.5f * B), 0, B - 1);
      };
      b = static_cast<size_t>(bin(n.x()) + B * (bin(n.y()) + B * bin(n.z())));
    }
    buckets[b].push_back(static_cast<int>(i));
  }
  size_t total = 0;
  for (const auto& b : buckets) total += b.size();
  if (total <= static_cast<size_t>(config.budget)) {
    for (const auto& b : buckets) out.insert(out.end(), b.begin(), b.end());
    std::sort(out.begin(), out.end());
    return out;
  }
  // Partial shuffles: each bucket only needs as many random picks as it can contribute.
  std::vector<size_t> taken(buckets.size(), 0);
  out.reserve(config.budget);
  while (out.size() < static_cast<size_t>(config.budget)) {
    for (size_t b = 0; b < buckets.size() && out.size() < static_cast<size_t>(config.budget); ++b) {
      auto& bucket = buckets[b];
      size_t& k = taken[b];
      if (k >= bucket.size()) continue;
      std::uniform_int_distribution<size_t> pick(k, bucket.size() - 1);
      std::swap(bucket[k], bucket[pick(rng)]);
      out.push_back(bucket[k]);
      ++k;
    }
  }
  std::sort(out.begin(), out.end());  // memory order for the association loop
  return out;
}

namespace {

// Indices of the points with a finite point and (when present) normal, ascending.
std::vector<int> FiniteIndices(const PointCloud& cloud) {
  std::vector<int> finite(cloud.size());
  const bool normals = cloud.has_normals();
  size_t n = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {  // branch-free: invalid pixels come in runs
    finite[n] = static_cast<int>(i);
    n += Finite(cloud.points[i]) && (!normals || Finite(cloud.normals[i]));
  }
  finite.resize(n);
  return finite;
}

// 1 / (the density of normals at each point's normal): the normals splatted trilinearly over the
// normal-space cells (cell centres at integer coordinates 0 .. B-1), the density read back the
// same way. A normal's 8 corners are base + {0, 1} + {0, B} + {0, B^2} (the upper corner folds
// onto the lower one, with weight 0, when B = 1), corner m = bits (x, y, z).
std::vector<float> InverseNormalDensity(const PointCloud& cloud, const std::vector<int>& points,
                                        int B) {
  std::vector<float> density(static_cast<size_t>(B) * B * B, 0.0f);
  const size_t step_x = B > 1 ? 1 : 0, step_y = step_x * B, step_z = step_y * B;
  size_t offset[8];
  for (int m = 0; m < 8; ++m)
    offset[m] = ((m & 1) ? step_x : 0) + ((m & 2) ? step_y : 0) + ((m & 4) ? step_z : 0);
  const float scale = 0.5f * static_cast<float>(B), top = static_cast<float>(B - 1);
  const int max_base = std::max(B - 2, 0);
  auto splat = [&](const Eigen::Vector3f& n, NormalSplat* out) {
    float lo[3], hi[3];
    size_t idx = 0, stride = 1;
    for (int d = 0; d < 3; ++d) {
      const float g = std::clamp((n[d] + 1.0f) * scale - 0.5f, 0.0f, top);
      const int i0 = std::min(static_cast<int>(g), max_base);
      const float f = B > 1 ? g - static_cast<float>(i0) : 0.0f;
      lo[d] = 1.0f - f;
      hi[d] = f;
      idx += static_cast<size_t>(i0) * stride;
      stride *= static_cast<size_t>(B);
    }
    const float xy[4] = {lo[0] * lo[1], hi[0] * lo[1], lo[0] * hi[1], hi[0] * hi[1]};
    for (int m = 0; m < 4; ++m) {
      out->weight[m] = xy[m] * lo[2];
      out->weight[m + 4] = xy[m] * hi[2];
    }
    out->cell = idx;
  };
  std::vector<NormalSplat> splats(points.size());  // computed once, read twice
  for (size_t k = 0; k < points.size(); ++k) {
    NormalSplat& sp = splats[k];
    splat(cloud.normals[points[k]], &sp);
    for (int m = 0; m < 8; ++m) density[sp.cell + offset[m]] += sp.weight[m];
  }
  std::vector<float> weight(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    const NormalSplat& sp = splats[k];
    float d = 0.0f;
    for (int m = 0; m < 8; ++m) d += sp.weight[m] * density[sp.cell + offset[m]];
    weight[k] = 1.0f / std::max(d, 1e-3f);
  }
  return weight;
}

// Of `points`, the `budget` with the largest keys, in ascending order. The threshold key comes
// from a radix selection on the keys' bits (three histogram passes, 11 + 11 + 10 bits, no
// data-dependent branches: a comparison-based selection mispredicts half of its branches), then
// one pass in memory order; keys equal to the threshold are taken first come, first served.
std::vector<int> LargestKeys(const std::vector<int>& points, const std::vector<float>& key,
                             int budget) {
  // Float order as unsigned order, reversed: the largest key has the smallest code.
  std::vector<uint32_t> code(key.size());
  for (size_t k = 0; k < key.size(); ++k) {
    uint32_t b;
    std::memcpy(&b, &key[k], sizeof b);
    code[k] = ~(b & 0x80000000u ? ~b : b | 0x80000000u);
  }
  uint32_t prefix = 0, mask = 0;
  uint32_t need = static_cast<uint32_t>(budget);  // of the codes matching the prefix
  const int shifts[3] = {21, 10, 0}, widths[3] = {11, 11, 10};
  for (int pass = 0; pass < 3; ++pass) {
    const uint32_t bins = 1u << widths[pass], bin_mask = bins - 1;
    uint32_t hist[2048] = {0};
    for (uint32_t c : code) hist[(c >> shifts[pass]) & bin_mask] += (c & mask) == prefix;
    uint32_t b = 0;
    while (hist[b] < need) need -= hist[b++];
    prefix |= b << shifts[pass];
    mask |= bin_mask << shifts[pass];
  }
  std::vector<int> out(static_cast<size_t>(budget) + 1);  // +1: the branch-free write below
  size_t n = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    const bool tie = code[k] == prefix && need > 0;
    out[n] = points[k];
    n += code[k] < prefix || tie;
    need -= tie;
  }
  out.resize(n);
  return out;
}

// log(u) of the first n uniform draws of std::mt19937(seed): the same for every cloud sampled with
// that seed, so they are drawn (and their logarithms taken) once per thread, not per frame.
const std::vector<float>& LogUniformDraws(uint32_t seed, size_t n) {
  struct Draws {
    uint32_t seed = 0;
    std::vector<float> log_u;
  };
  thread_local Draws d;
  if (d.seed != seed || d.log_u.size() < n) {
    const size_t size = std::max(n, d.seed == seed ? 2 * d.log_u.size() : size_t{0});
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(std::numeric_limits<float>::min(), 1.0f);
    d.seed = seed;
    d.log_u.resize(size);
    for (float& v : d.log_u) v = std::log(U(rng));
  }
  return d.log_u;
}

}  // namespace

std::vector<int> SmoothNormalSpaceSample(const PointCloud& cloud,
                                         const PointSelectionConfig& config) {
  if (!config.Validate().empty() || cloud.empty()) return {};
  std::vector<int> finite = FiniteIndices(cloud);
  if (finite.size() <= static_cast<size_t>(config.budget)) return finite;
  const std::vector<float> weight = cloud.has_normals()
                                        ? InverseNormalDensity(cloud, finite, config.bins_per_axis)
                                        : std::vector<float>(finite.size(), 1.0f);
  // Weighted sampling without replacement (Efraimidis & Spirakis): the largest log(u) / w.
  const std::vector<float>& log_u = LogUniformDraws(config.seed, finite.size());
  std::vector<float> key(finite.size());
  for (size_t k = 0; k < finite.size(); ++k) key[k] = log_u[k] / weight[k];
  return LargestKeys(finite, key, config.budget);
}

std::vector<int> SelectPoints(const PointCloud& cloud, const PointSelectionConfig& config) {
  return config.method == PointSelectionMethod::kNormalSpaceBuckets
             ? NormalSpaceSample(cloud, config)
             : SmoothNormalSpaceSample(cloud, config);
}

PointCloud SubsetCloud(const PointCloud& cloud, const std::vector<int>& indices) {
  PointCloud out;
  out.width = cloud.width;
  out.height = cloud.height;
  const bool normals = cloud.has_normals(), colors = cloud.has_colors(),
             sigma = cloud.has_range_sigma();
  const bool organized = cloud.pixel_index.size() == cloud.points.size();
  out.points.reserve(indices.size());
  for (int i : indices) {
    if (i < 0 || static_cast<size_t>(i) >= cloud.size()) continue;
    out.points.push_back(cloud.points[i]);
    if (normals) out.normals.push_back(cloud.normals[i]);
    if (colors) out.colors.push_back(cloud.colors[i]);
    if (sigma) out.range_sigma_m.push_back(cloud.range_sigma_m[i]);
    if (organized) out.pixel_index.push_back(cloud.pixel_index[i]);
  }
  return out;
}

PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_m) {
  PointCloud out;
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) return out;
  struct Acc {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
  };
  std::unordered_map<uint64_t, Acc> voxels;
  voxels.reserve(cloud.size());
  const double inv = 1.0 / voxel_m;
  for (const auto& p : cloud.points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d q = p.cast<double>() * inv;
    if (q.cwiseAbs().maxCoeff() > 1e6) continue;
    // 21 bits per axis, offset to positive.
    auto key = [](double c) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(c)) + (1 << 20)) & 0x1FFFFF;
    };
    const uint64_t k = key(q.x()) | (key(q.y()) << 21) | (key(q.z()) << 42);
    Acc& a = voxels[k];
    a.sum += p.cast<double>();
    ++a.n;
  }
  out.points.reserve(voxels.size());
  for (const auto& kv : voxels) out.points.push_back((kv.second.sum / kv.second.n).cast<float>());
  // unordered_map order is implementation-defined; sort for reproducible output.
  std::sort(out.points.begin(), out.points.end(),
            [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
              return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
            });
  return out;
}

}  // namespace tofslam::frontend
