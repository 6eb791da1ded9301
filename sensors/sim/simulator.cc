#include "sensors/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "sensors/geometry.h"
#include "sensors/io/run_writer.h"
#include "sensors/io/staging_dir.h"
#include "sensors/sim/sim_random.h"

namespace tofslam::sim {

namespace fs = std::filesystem;

Scene PrepareScene(const Scenario& sc, const Faults& faults, int seed, double survey_noise_m,
                   double survey_noise_deg) {
  Scene scene = sc.scene;
  auto find = [&](int id, const char* what) -> SceneTag& {
    for (SceneTag& t : scene.tags) {
      if (t.id == id) return t;
    }
    throw std::invalid_argument(std::string(what) + ": no tag with id " + std::to_string(id) +
                                " in the scenario");
  };
  for (const MovedLandmark& m : faults.moved_landmarks) {
    find(m.id, "moved landmark").T_world_tag.translation() += m.offset_m;
  }
  for (const MisidentifiedTag& m : faults.misidentified_tags) {
    if (m.rendered_id < 0 || m.rendered_id >= 587) {
      throw std::invalid_argument("mis-identified tag: rendered id out of tag36h11 range");
    }
    find(m.id, "mis-identified tag").rendered_id = m.rendered_id;
  }
  // Imperfect survey: landmarks.yaml gets each tag perturbed (translation per axis, rotation
  // vector per axis), from the seed's survey stream.
  Rng rng(static_cast<uint64_t>(seed), kStreamSurvey, 0);
  for (SceneTag& t : scene.tags) {
    if (survey_noise_m <= 0 && survey_noise_deg <= 0) break;
    Vector6d xi;
    for (int i = 0; i < 3; ++i) xi[i] = rng.Gauss(std::max(0.0, survey_noise_m));
    for (int i = 3; i < 6; ++i) xi[i] = rng.Gauss(std::max(0.0, survey_noise_deg) * M_PI / 180.0);
    t.T_world_tag_mapped = t.T_world_tag_mapped * ExpSE3(xi);
  }
  for (size_t i = 0; i < scene.tags.size(); ++i) scene.AddTagQuad(i);
  return scene;
}

namespace {

// The scenario's faults and the command line's, together.
Faults MergedFaults(const Faults& a, const Faults& x) {
  Faults f = a;
  f.slip_bursts.insert(f.slip_bursts.end(), x.slip_bursts.begin(), x.slip_bursts.end());
  f.depth_gaps.insert(f.depth_gaps.end(), x.depth_gaps.begin(), x.depth_gaps.end());
  f.moved_landmarks.insert(f.moved_landmarks.end(), x.moved_landmarks.begin(),
                           x.moved_landmarks.end());
  f.misidentified_tags.insert(f.misidentified_tags.end(), x.misidentified_tags.begin(),
                              x.misidentified_tags.end());
  f.kidnaps.insert(f.kidnaps.end(), x.kidnaps.begin(), x.kidnaps.end());
  return f;
}

// What run.yaml states: the nominal calibration, not the true one.
RunConfig NominalRunConfig(const Scenario& sc, bool with_rgb) {
  RunConfig config;
  config.name = sc.name;
  config.tof = sc.tof;
  config.has_rgb = with_rgb;
  config.rgb = sc.rgb;
  config.has_wheels = true;
  config.wheels = sc.wheels_nominal;
  config.T_base_cam = sc.T_base_cam_nominal;
  config.T_cam_rgb = sc.T_cam_rgb_nominal;
  const std::string err = config.Validate();
  if (!err.empty()) throw std::invalid_argument(sc.file + ": run configuration: " + err);
  return config;
}

// Encoders (with slip and kidnaps) and the ground truth at their stamps (100 Hz), the truth also
// while the robot is carried (encoders off).
void WriteWheelsAndTruth(const Scenario& sc, const SimOptions& opt, const Faults& faults,
                         const Trajectory& trajectory, const KidnappedPath& motion, double duration,
                         RunWriter* writer, SimResult* result) {
  WheelSimConfig wheels = sc.wheels;
  wheels.noise = opt.sensor_noise;
  wheels.slip_bursts = faults.slip_bursts;
  wheels.kidnaps = faults.kidnaps;
  for (const EncoderSample& e :
       SimulateEncoders(trajectory, wheels, duration, static_cast<uint64_t>(opt.seed))) {
    writer->AddEncoder(e);
    ++result->encoder_samples;
  }
  const long n_truth = static_cast<long>(std::floor(duration * wheels.truth.rate_hz + 1e-9));
  for (long k = 0; k <= n_truth; ++k) {
    const double t = static_cast<double>(k) / wheels.truth.rate_hz;
    writer->AddGroundTruth(t, motion.T_world_base(t));
  }
}

// The ToF and colour frames, in chunks of one second: colour frames render on worker threads
// (each into its own slot with its own noise stream) while this thread renders and writes the
// ToF frames. Cameras are off while the robot is carried, the ToF camera also in depth gaps.
void RenderCameras(const Scenario& sc, const SimOptions& opt, const Faults& faults,
                   const Scene& scene, const KidnappedPath& motion, double duration, bool with_rgb,
                   RunWriter* writer, SimResult* result) {
  const uint64_t seed = static_cast<uint64_t>(opt.seed);
  TofSimConfig tof_sim = sc.tof_sim;
  tof_sim.noise = opt.sensor_noise;
  const TofRenderer tof(sc.tof, tof_sim);
  ColorSimConfig rgb_sim = sc.rgb_sim;
  rgb_sim.noise = opt.sensor_noise;
  const ColorRenderer rgb(sc.rgb.intrinsics, rgb_sim);
  const bool moving = !scene.movers.empty();
  const long n_tof = static_cast<long>(std::floor(duration * sc.tof.rate_hz + 1e-9)) + 1;
  const long n_rgb =
      with_rgb ? static_cast<long>(std::floor(duration * sc.rgb.rate_hz + 1e-9)) + 1 : 0;
  auto cam_pose = [&](double t) { return motion.T_world_base(t) * sc.T_base_cam; };
  const int threads = std::max(1, opt.threads);
  long next_tof = 0, next_rgb = 0;
  for (double chunk_end = 1.0;; chunk_end += 1.0) {
    const bool last = chunk_end > duration;
    long rgb_end = next_rgb;
    while (rgb_end < n_rgb && (last || rgb_end / sc.rgb.rate_hz < chunk_end)) ++rgb_end;
    std::vector<ColorImage> images(static_cast<size_t>(rgb_end - next_rgb));
    std::vector<std::thread> workers;
    for (int w = 0; w < threads && !images.empty(); ++w) {
      workers.emplace_back([&, w, first = next_rgb]() {
        for (size_t i = static_cast<size_t>(w); i < images.size(); i += threads) {
          const long k = first + static_cast<long>(i);
          const double t = k / sc.rgb.rate_hz;
          if (motion.Carried(t)) continue;
          const std::vector<Quad> quads = moving ? scene.QuadsAt(t) : std::vector<Quad>();
          images[i].stamp = t;
          images[i].image = rgb.Render(moving ? quads : scene.quads, scene.materials,
                                       cam_pose(t) * sc.T_cam_rgb, seed, static_cast<uint64_t>(k));
        }
      });
    }
    for (; next_tof < n_tof && (last || next_tof / sc.tof.rate_hz < chunk_end); ++next_tof) {
      const double t = next_tof / sc.tof.rate_hz;
      if (faults.InDepthGap(t) || motion.Carried(t)) continue;
      const std::vector<Quad> quads = moving ? scene.QuadsAt(t) : std::vector<Quad>();
      writer->AddDepth(tof.Render(moving ? quads : scene.quads, scene.materials, cam_pose(t), t,
                                  seed, static_cast<uint64_t>(next_tof)));
      ++result->depth_frames;
    }
    for (std::thread& th : workers) th.join();
    for (size_t i = 0; i < images.size(); ++i) {
      if (motion.Carried(static_cast<double>(next_rgb + static_cast<long>(i)) / sc.rgb.rate_hz))
        continue;
      writer->AddColor(images[i], /*jpeg=*/true);
      ++result->color_frames;
    }
    next_rgb = rgb_end;
    if (opt.progress) {
      opt.progress(std::min(1.0, chunk_end / std::max(duration, 1e-9)),
                   std::to_string(result->depth_frames) + " depth, " +
                       std::to_string(result->color_frames) + " colour frames");
    }
    if (last) break;
  }
}

// truth.yaml: what the run's files do not say (true calibration, tags, faults, chessboard).
SimTruth Truth(const Scenario& sc, const SimOptions& opt, const Scene& scene,
               const Faults& faults) {
  SimTruth truth;
  truth.scenario = sc.name;
  truth.seed = opt.seed;
  truth.wheels = sc.wheels.truth;
  truth.steering_bias_rad = sc.wheels.steering_bias_rad;
  truth.slip_noise_m_per_sqrt_m = sc.wheels.slip_noise_m_per_sqrt_m;
  truth.T_base_cam = sc.T_base_cam;
  truth.T_cam_rgb = sc.T_cam_rgb;
  if (scene.chessboard_mover >= 0) {
    truth.has_chessboard = true;
    // The board's inner corner grid: cols x rows from the corner list.
    const auto& c = scene.chessboard_corners_board;
    int cols = 0;
    while (cols < static_cast<int>(c.size()) && c[static_cast<size_t>(cols)].y() == c[0].y())
      ++cols;
    truth.chessboard_inner_cols = cols;
    truth.chessboard_inner_rows = cols > 0 ? static_cast<int>(c.size()) / cols : 0;
    truth.chessboard_square_m = c.size() > 1 ? c[1].x() - c[0].x() : 0.0;
  }
  for (const SceneTag& t : scene.tags) {
    truth.tags.push_back({t.id, t.rendered_id, t.size_m, t.T_world_tag, t.T_world_tag_mapped});
  }
  truth.slip_bursts = faults.slip_bursts;
  truth.depth_gaps = faults.depth_gaps;
  truth.kidnaps = faults.kidnaps;
  return truth;
}

}  // namespace

LandmarkMap SurveyedLandmarks(const Scene& scene) {
  LandmarkMap map;
  for (const SceneTag& t : scene.tags) {
    Landmark lm;
    lm.id = t.id;
    lm.size_m = t.size_m;
    lm.T_world_tag = t.T_world_tag_mapped;
    map.tags[t.id] = lm;
  }
  return map;
}

SimResult Simulate(const Scenario& sc, const SimOptions& opt) {
  if (opt.out_dir.empty()) throw std::invalid_argument("no output directory given");
  const Faults faults = MergedFaults(sc.faults, opt.extra_faults);
  const double survey_m = opt.survey_noise_m >= 0 ? opt.survey_noise_m : sc.survey_noise_m;
  const double survey_deg = opt.survey_noise_deg >= 0 ? opt.survey_noise_deg : sc.survey_noise_deg;
  const Scene scene = PrepareScene(sc, faults, opt.seed, survey_m, survey_deg);
  PathConfig path = sc.path;
  if (opt.laps > 0) path.laps = opt.laps;
  const Trajectory trajectory = Trajectory::Build(path);
  const KidnappedPath motion(trajectory, faults.kidnaps);  // the path itself without kidnaps
  double duration = sc.duration_s > 0 ? sc.duration_s : trajectory.duration_s();
  if (opt.duration_s > 0) duration = std::min(duration, opt.duration_s);
  const bool with_rgb = sc.has_rgb && opt.write_rgb;
  const RunConfig config = NominalRunConfig(sc, with_rgb);

  // Written whole or not at all; an earlier run in out_dir is replaced at the end.
  StagingDir staging(opt.out_dir, StagingDir::Existing::kReplaceRun);
  RunWriter writer(staging.path(), config);
  if (!scene.tags.empty()) writer.SetLandmarks(SurveyedLandmarks(scene));
  SimResult result;
  result.duration_s = duration;
  result.path_length_m = trajectory.ArcLengthAt(duration);
  WriteWheelsAndTruth(sc, opt, faults, trajectory, motion, duration, &writer, &result);
  RenderCameras(sc, opt, faults, scene, motion, duration, with_rgb, &writer, &result);
  SaveSimTruth((fs::path(staging.path()) / "truth.yaml").string(), Truth(sc, opt, scene, faults));
  writer.Close();
  staging.Commit();
  return result;
}

}  // namespace tofslam::sim
