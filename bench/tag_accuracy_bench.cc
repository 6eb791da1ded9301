// Tag pose accuracy on a simulated run (not a timing benchmark: it prints figures). Every
// LandmarkObservation of frontend/landmark_observer is compared with the true T_cam_tag =
// (T_world_base_gt(t) * T_base_cam_true)^-1 * T_world_tag_true (truth.yaml: the real tag poses, not
// landmarks.yaml's surveyed ones), grouped by source (rgb / amplitude) and distance. The observer
// runs twice: with the depth refinement (as the pipeline does) and image-only (refinement off),
// so the table shows what the depth plane buys.
//   build/bin/tofslam_simulate --scenario room --seed 1 --out /tmp/room1
//   build/bin/tag_accuracy_bench /tmp/room1 [FRAME_STEP [DECIMATE]]
// The detector is the pipeline's (DefaultTagConfig); DECIMATE overrides its quad_decimate.
// Colour images are paired with the ToF frame of the same stamp (the simulator's 10 Hz colour
// stamps coincide with every second 20 Hz ToF stamp); other ToF frames get amplitude only.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "frontend/keyframe_frontend.h"  // DefaultTagConfig
#include "frontend/landmark_observer.h"
#include "sensors/geometry.h"
#include "sensors/io/run_reader.h"
#include "sensors/sim/sim_truth.h"

namespace {

using namespace tofslam;

struct Errors {
  std::vector<double> pos_m, rot_deg;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::lround(p / 100.0 * (v.size() - 1))))];
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

Eigen::Isometry3d GroundTruthAt(const std::vector<StampedPose>& gt, double t) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t,
                             [](const StampedPose& p, double s) { return p.stamp < s; });
  if (it == gt.begin()) return it->pose;
  if (it == gt.end()) return gt.back().pose;
  const auto& b = *it;
  const auto& a = *(it - 1);
  return InterpolatePoseAt(a.stamp, a.pose, b.stamp, b.pose, t);
}

std::string DistanceBin(double d) {
  if (d < 1.0) return "0-1m";
  if (d < 2.0) return "1-2m";
  if (d < 3.0) return "2-3m";
  if (d < 4.0) return "3-4m";
  return ">4m";
}

void Measure(const RunReader& run, const sim::SimTruth& truth, bool refine, int step,
             const frontend::TagDetectorConfig& tags) {
  frontend::LandmarkObserverConfig oc;
  if (!refine) oc.refine.min_points = 1 << 30;  // never enough points: image pose only
  frontend::LandmarkObserver obs(run.config(), *run.landmarks(), tags, oc);
  std::map<int, Eigen::Isometry3d> T_world_tag;
  for (const auto& t : truth.tags) T_world_tag[t.id] = t.T_world_tag;
  std::map<std::string, Errors> by_key;  // "source distance"
  size_t rgb_j = 0;
  for (size_t i = 0; i < run.depth().size(); i += step) {
    const DepthFrame f = run.LoadDepthFrame(i);
    while (rgb_j < run.rgb().size() && run.rgb()[rgb_j].stamp < f.stamp - 1e-6) ++rgb_j;
    ColorImage rgb;
    const bool with_rgb =
        rgb_j < run.rgb().size() && std::abs(run.rgb()[rgb_j].stamp - f.stamp) < 1e-6;
    if (with_rgb) rgb = run.LoadColor(rgb_j);
    const auto o =
        obs.Observe(f, nullptr, with_rgb ? &rgb : nullptr, Eigen::Isometry3d::Identity());
    const Eigen::Isometry3d T_world_cam =
        GroundTruthAt(run.groundtruth(), f.stamp) * truth.T_base_cam;
    for (const auto& ob : o) {
      auto it = T_world_tag.find(ob.tag_id);
      if (it == T_world_tag.end()) continue;
      const Eigen::Isometry3d T_true = T_world_cam.inverse() * it->second;
      const double d = T_true.translation().norm();
      for (const std::string& key : {ob.source + " " + DistanceBin(d), ob.source + " all"}) {
        by_key[key].pos_m.push_back((ob.T_cam_tag.translation() - T_true.translation()).norm());
        by_key[key].rot_deg.push_back(RotationAngle(T_true.inverse() * ob.T_cam_tag) * 180.0 /
                                      M_PI);
      }
    }
    if (i % 100 == 0)
      std::fprintf(stderr, "\rtag_accuracy_bench: frame %zu / %zu", i, run.depth().size());
  }
  std::fprintf(stderr, "\n");
  std::printf("\n%s (accepted %zu: rgb %zu, amplitude %zu, depth-refined %zu)\n",
              refine ? "with depth refinement" : "image only", obs.stats().accepted,
              obs.stats().accepted_rgb, obs.stats().accepted_amplitude, obs.stats().depth_refined);
  std::printf(
      "| source | distance | n | pos mean mm | pos median mm | pos p90 mm | pos max mm | rot mean "
      "deg | "
      "rot median deg | rot p90 deg | rot max deg "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [key, e] : by_key) {
    const auto sp = key.find(' ');
    std::vector<double> mm;
    for (double p : e.pos_m) mm.push_back(1e3 * p);
    std::printf("| %s | %s | %zu | %.1f | %.1f | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f |\n",
                key.substr(0, sp).c_str(), key.substr(sp + 1).c_str(), e.pos_m.size(), Mean(mm),
                Percentile(mm, 50), Percentile(mm, 90), Percentile(mm, 100), Mean(e.rot_deg),
                Percentile(e.rot_deg, 50), Percentile(e.rot_deg, 90), Percentile(e.rot_deg, 100));
  }
  for (const auto& [reason, n] : obs.stats().rejected)
    std::printf("rejected %s %zu\n", reason.c_str(), n);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: tag_accuracy_bench RUN [FRAME_STEP [DECIMATE]]  (RUN: a simulated run with "
        "truth.yaml)\n");
    return 2;
  }
  try {
    const RunReader run = RunReader::Open(argv[1]);
    const sim::SimTruth truth = sim::LoadSimTruth(std::string(argv[1]) + "/truth.yaml");
    const int step = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
    frontend::TagDetectorConfig tags = frontend::DefaultTagConfig();
    if (argc > 3) tags.decimate = std::atof(argv[3]);
    if (!run.landmarks() || run.groundtruth().empty()) {
      std::fprintf(stderr,
                   "tag_accuracy_bench: the run needs landmarks.yaml and groundtruth.txt\n");
      return 1;
    }
    std::printf("run %s: %zu depth frames, %zu colour images, step %d, quad_decimate %.2f\n",
                argv[1], run.depth().size(), run.rgb().size(), step, tags.decimate);
    std::printf(
        "T_cam_rgb run.yaml vs truth: %.4f deg, %.2f mm\n",
        RotationAngle(truth.T_cam_rgb.inverse() * run.config().T_cam_rgb) * 180.0 / M_PI,
        1e3 * (truth.T_cam_rgb.translation() - run.config().T_cam_rgb.translation()).norm());
    Measure(run, truth, true, step, tags);
    Measure(run, truth, false, step, tags);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tag_accuracy_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
