// Tag detection speed (issue 19: <= 2 ms per call), on the simulator's corridor_loop frames that
// have a tag within 4 m in front of the colour camera (true poses; seed 1, up to 40 frames),
// with the pipeline's detector config (frontend/keyframe_frontend.h DefaultTagConfig): the
// 640x480 colour image (grey conversion included) and the 64x48 amplitude image (upsampled 4x).
// The detections counter is the mean number of tags found per call; the predicted-region case
// searches only where the surveyed tags project (true pose, 2 cm / 0.5 deg uncertainty).
//   build/bin/tag_detect_bench
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "frontend/apriltag_detector.h"
#include "frontend/keyframe_frontend.h"
#include "frontend/tag_search_region.h"
#include "sensors/sim/color_renderer.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"
#include "sensors/sim/tof_renderer.h"

namespace {

using namespace tofslam;

struct Frames {
  std::vector<ImageRgb8> colour;
  std::vector<ImageU16> amplitude;
  std::vector<frontend::PixelRegion> region;  // where the tags are predicted (true pose)
};

const Frames& TagFrames() {
  static const Frames f = [] {
    const sim::Scenario sc =
        sim::LoadScenario(std::string(TOFSLAM_DATASETS) + "/scenarios/corridor_loop.yaml");
    const sim::Scene scene = sim::PrepareScene(sc, {}, 1, 0, 0);
    const sim::Trajectory tr = sim::Trajectory::Build(sc.path);
    const sim::TofRenderer tof(sc.tof, sc.tof_sim);
    const sim::ColorRenderer rgb(sc.rgb.intrinsics, sc.rgb_sim);
    const LandmarkMap map = sim::SurveyedLandmarks(scene);
    Frames out;
    for (double t = 0; t < tr.duration_s() && out.colour.size() < 40; t += 0.5) {
      const Eigen::Isometry3d T_world_cam = tr.T_world_base(t) * sc.T_base_cam;
      const Eigen::Isometry3d T_world_rgb = T_world_cam * sc.T_cam_rgb;
      bool tag_in_view = false;
      for (const sim::SceneTag& tag : scene.tags) {
        const Eigen::Vector3d p = T_world_rgb.inverse() * tag.T_world_tag.translation();
        const double u = sc.rgb.intrinsics.fx_px * p.x() / p.z() + sc.rgb.intrinsics.cx_px;
        tag_in_view |= p.z() > 0.3 && p.z() < 4.0 && u > 0 && u < sc.rgb.intrinsics.width_px;
      }
      if (!tag_in_view) continue;
      const uint64_t k = out.colour.size();
      // A tracker uncertainty of 2 cm and 0.5 deg (the region grows with it).
      out.region.push_back(frontend::TagSearchRegion(sc.rgb.intrinsics, T_world_rgb.inverse(), map,
                                                     6.0, 0.02, 0.5 * M_PI / 180.0, {}));
      out.colour.push_back(rgb.Render(scene.quads, scene.materials, T_world_rgb, 1, k));
      out.amplitude.push_back(
          tof.Render(scene.quads, scene.materials, T_world_cam, t, 1, k).amplitude);
    }
    return out;
  }();
  return f;
}

void BM_DetectColour640x480(benchmark::State& state) {
  const Frames& f = TagFrames();
  frontend::TagDetectorConfig config = frontend::DefaultTagConfig();
  config.decimate = static_cast<double>(state.range(0));
  const frontend::AprilTagDetector detector(config);
  size_t k = 0, found = 0;
  for (auto _ : state) {
    const ImageRgb8& img = f.colour[k++ % f.colour.size()];
    cv::Mat m(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
    cv::Mat gray;
    cv::cvtColor(m, gray, cv::COLOR_RGB2GRAY);
    found += detector.DetectGray(gray.cols, gray.rows, gray.ptr<uint8_t>()).size();
  }
  state.counters["frames"] = static_cast<double>(f.colour.size());
  state.counters["detections"] = static_cast<double>(found) / static_cast<double>(k);
}
// Arg: quad_decimate (2: the pipeline's). 3 is 2.3x faster on the whole image, but in
// tag_accuracy_bench on the room run it accepts 4 % fewer tags, with a worse rotation at 2-3 m
// (docs/experiments.md, "Start-up, Jacobians and blind tag searches").
BENCHMARK(BM_DetectColour640x480)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

// Only where the known tags are predicted (frontend/tag_search_region.h), as the pipeline's
// detections between its blind ones do.
void BM_DetectColourPredictedRegion(benchmark::State& state) {
  const Frames& f = TagFrames();
  const frontend::AprilTagDetector detector(frontend::DefaultTagConfig());
  size_t k = 0, found = 0;
  double area = 0;
  for (auto _ : state) {
    const size_t i = k++ % f.colour.size();
    const ImageRgb8& img = f.colour[i];
    cv::Mat m(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
    cv::Mat gray;
    cv::cvtColor(m, gray, cv::COLOR_RGB2GRAY);
    const frontend::PixelRegion& r = f.region[i];
    found += detector
                 .DetectGrayRegion(gray.cols, gray.rows, gray.ptr<uint8_t>(), r.x0, r.y0, r.width(),
                                   r.height())
                 .size();
    area += static_cast<double>(r.width()) * r.height() / (img.width * img.height);
  }
  state.counters["detections"] = static_cast<double>(found) / static_cast<double>(k);
  state.counters["area_fraction"] = area / static_cast<double>(k);
}
BENCHMARK(BM_DetectColourPredictedRegion)->Unit(benchmark::kMillisecond);

void BM_DetectAmplitude64x48(benchmark::State& state) {
  const Frames& f = TagFrames();
  const frontend::AprilTagDetector detector(frontend::DefaultTagConfig());
  size_t k = 0, found = 0;
  for (auto _ : state) found += detector.Detect(f.amplitude[k++ % f.amplitude.size()]).size();
  state.counters["detections"] = static_cast<double>(found) / static_cast<double>(k);
}
BENCHMARK(BM_DetectAmplitude64x48)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
