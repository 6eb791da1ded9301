#include "backend/relocalization.h"

#include <cmath>
#include <set>

#include "sensors/geometry.h"

namespace tofslam::backend {

namespace {

constexpr size_t kMaxFixes = 64;  // bounded memory: the oldest go first

bool Agree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const RelocalizationConfig& c) {
  return (a.head<2>() - b.head<2>()).norm() <= c.agreement_m &&
         std::abs(WrapAngle(a.z() - b.z())) <= c.agreement_deg * M_PI / 180.0;
}

}  // namespace

void RejectionStreak::Add(const RejectedFix& fix) {
  fixes_.push_back(fix);
  std::vector<RejectedFix> kept;
  for (const RejectedFix& f : fixes_) {
    if (fix.stamp - f.stamp <= config_.max_age_s) kept.push_back(f);
  }
  if (kept.size() > kMaxFixes) kept.erase(kept.begin(), kept.end() - kMaxFixes);
  fixes_.swap(kept);
}

std::optional<RelocalizationFix> RejectionStreak::Check(
    const std::map<int64_t, Eigen::Isometry3d>& estimate, int64_t newest_id) const {
  if (!config_.enabled) return std::nullopt;
  auto newest = estimate.find(newest_id);
  if (newest == estimate.end()) return std::nullopt;
  // 1. Every fix moved to the newest keyframe: T_fix * (T_est_k^-1 T_est_newest), planar.
  std::vector<Eigen::Vector3d> moved;
  std::vector<const RejectedFix*> sources;
  for (const RejectedFix& f : fixes_) {
    auto it = estimate.find(f.keyframe_id);
    if (it == estimate.end()) continue;
    moved.push_back(Se3ToSe2(f.T_world_base_fix * (it->second.inverse() * newest->second)));
    sources.push_back(&f);
  }
  // 2. The largest set agreeing with one of them (by distinct tags, then by keyframes).
  std::optional<RelocalizationFix> best;
  size_t best_keyframes = 0;
  for (size_t i = 0; i < moved.size(); ++i) {
    std::set<int> tags;
    std::set<int64_t> keyframes;
    std::vector<size_t> members;
    for (size_t j = 0; j < moved.size(); ++j) {
      if (!Agree(moved[i], moved[j], config_)) continue;
      members.push_back(j);
      tags.insert(sources[j]->observation.tag_id);
      keyframes.insert(sources[j]->keyframe_id);
    }
    // 3. Enough: two or more tags, or one tag over min_keyframes_single_tag keyframes.
    const bool several_tags = static_cast<int>(tags.size()) >= config_.min_tags;
    const bool one_tag = static_cast<int>(keyframes.size()) >= config_.min_keyframes_single_tag &&
                         (moved[i].head<2>() - newest->second.translation().head<2>()).norm() <=
                             config_.single_tag_max_correction_m;
    if (!several_tags && !one_tag) continue;
    if (best && (static_cast<int>(tags.size()) < best->distinct_tags ||
                 (static_cast<int>(tags.size()) == best->distinct_tags &&
                  keyframes.size() <= best_keyframes))) {
      continue;
    }
    // 4. Their mean (planar; circular mean of the yaw) is the newest keyframe's pose.
    RelocalizationFix fix;
    Eigen::Vector2d xy = Eigen::Vector2d::Zero(), cs = Eigen::Vector2d::Zero();
    for (size_t j : members) {
      xy += moved[j].head<2>();
      cs += Eigen::Vector2d(std::cos(moved[j].z()), std::sin(moved[j].z()));
      fix.agreeing.push_back(*sources[j]);
    }
    xy /= static_cast<double>(members.size());
    fix.T_world_base_newest = Se2ToSe3(xy.x(), xy.y(), std::atan2(cs.y(), cs.x()));
    fix.distinct_tags = static_cast<int>(tags.size());
    best_keyframes = keyframes.size();
    best = fix;
  }
  return best;
}

}  // namespace tofslam::backend
