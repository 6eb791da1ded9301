// Normal-space sampling and voxel downsampling.
#include "frontend/point_selection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

std::vector<int> SmoothNormalSpaceSample(const PointCloud& cloud,
                                         const PointSelectionConfig& config) {
  std::vector<int> out;
  if (!config.Validate().empty() || cloud.empty()) return out;
  std::vector<int> finite;
  finite.reserve(cloud.size());
  const bool normals = cloud.has_normals();
  for (size_t i = 0; i < cloud.size(); ++i)
    if (Finite(cloud.points[i]) && (!normals || Finite(cloud.normals[i])))
      finite.push_back(static_cast<int>(i));
  if (finite.size() <= static_cast<size_t>(config.budget)) return finite;
  const int B = config.bins_per_axis;
  // Trilinear splatting over the normal-space cells (cell centres at integer coordinates
  // 0 .. B-1): each normal's 8 corners are base + {0, 1} + {0, B} + {0, B^2} (the upper corner
  // folds onto the lower one, with weight 0, when B = 1), corner m = bits (x, y, z).
  std::vector<float> weight(finite.size(), 1.0f);
  if (normals) {
    std::vector<float> density(static_cast<size_t>(B) * B * B, 0.0f);
    const size_t step_x = B > 1 ? 1 : 0, step_y = step_x * B, step_z = step_y * B;
    size_t offset[8];
    for (int m = 0; m < 8; ++m)
      offset[m] = ((m & 1) ? step_x : 0) + ((m & 2) ? step_y : 0) + ((m & 4) ? step_z : 0);
    auto splat = [B](const Eigen::Vector3f& n, NormalSplat* out) {
      float* w = out->weight;
      float lo[3], hi[3];
      size_t idx = 0, stride = 1;
      for (int d = 0; d < 3; ++d) {
        const float g =
            std::clamp((n[d] + 1.0f) * 0.5f * B - 0.5f, 0.0f, static_cast<float>(B - 1));
        const int i0 = std::min(static_cast<int>(g), std::max(B - 2, 0));
        const float f = B > 1 ? g - i0 : 0.0f;
        lo[d] = 1.0f - f;
        hi[d] = f;
        idx += static_cast<size_t>(i0) * stride;
        stride *= static_cast<size_t>(B);
      }
      for (int m = 0; m < 8; ++m)
        w[m] = ((m & 1) ? hi[0] : lo[0]) * ((m & 2) ? hi[1] : lo[1]) * ((m & 4) ? hi[2] : lo[2]);
      out->cell = idx;
    };
    std::vector<NormalSplat> splats(finite.size());  // computed once, read twice
    for (size_t k = 0; k < finite.size(); ++k) {
      splat(cloud.normals[finite[k]], &splats[k]);
      for (int m = 0; m < 8; ++m) density[splats[k].cell + offset[m]] += splats[k].weight[m];
    }
    for (size_t k = 0; k < finite.size(); ++k) {
      const NormalSplat& sp = splats[k];
      float d = 0.0f;
      for (int m = 0; m < 8; ++m) d += sp.weight[m] * density[sp.cell + offset[m]];
      weight[k] = 1.0f / std::max(d, 1e-3f);
    }
  }
  // Weighted sampling without replacement (Efraimidis & Spirakis): the largest log(u) / w.
  std::mt19937 rng(config.seed);
  std::uniform_real_distribution<float> U(std::numeric_limits<float>::min(), 1.0f);
  std::vector<std::pair<float, int>> key(finite.size());
  for (size_t k = 0; k < finite.size(); ++k) key[k] = {std::log(U(rng)) / weight[k], finite[k]};
  std::nth_element(key.begin(), key.begin() + config.budget, key.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  // In memory order for the association loop (a mark per point instead of a sort).
  std::vector<char> keep(cloud.size(), 0);
  for (int k = 0; k < config.budget; ++k) keep[key[k].second] = 1;
  out.reserve(config.budget);
  for (int i : finite)
    if (keep[i]) out.push_back(i);
  return out;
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
