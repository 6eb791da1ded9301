// The simulator: turns a scenario into a run directory (datasets/README.md) plus truth.yaml.
// Deterministic: the same scenario, seed and options give the same bytes (every noise stream is
// keyed by seed, sensor and frame index, so thread scheduling cannot change the output; no
// timestamps or host data are written). A different seed changes only noise (sensor noise, wheel
// slip noise, survey noise), never the world, the path or the calibration.
//
// Usage from C++:
//   tofslam::sim::Scenario sc = tofslam::sim::LoadScenario(
//       tofslam::sim::ResolveScenarioPath("corridor_loop"));
//   tofslam::sim::SimOptions opt;
//   opt.seed = 1; opt.out_dir = "/tmp/run"; opt.duration_s = 10;  // 0: whole scenario
//   tofslam::sim::SimResult r = tofslam::sim::Simulate(sc, opt);
//   auto run = tofslam::RunReader::Open("/tmp/run");
//   auto truth = tofslam::sim::LoadSimTruth("/tmp/run/truth.yaml");
#pragma once

#include <functional>
#include <string>

#include "sensors/landmark_map.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/sim_truth.h"

namespace tofslam::sim {

struct SimOptions {
  int seed = 1;
  std::string out_dir;
  double duration_s = 0.0;  // > 0: stop earlier than the scenario
  int laps = 0;             // > 0: drive the scenario's closed path this many times
  int threads = 2;          // colour rendering threads
  bool write_rgb = true;
  bool sensor_noise = true;      // false: exact ToF, colour and wheel readings (tests)
  Faults extra_faults;           // added to the scenario's own (command-line faults)
  double survey_noise_m = -1.0;  // >= 0 overrides the scenario's landmark survey noise
  double survey_noise_deg = -1.0;
  // Called now and then with the fraction done and a short status.
  std::function<void(double, const std::string&)> progress;
};

struct SimResult {
  double duration_s = 0.0;
  double path_length_m = 0.0;
  int encoder_samples = 0;
  int depth_frames = 0;
  int color_frames = 0;
};

// The scene with the faults applied and the tag quads added, the truth that goes with it.
// Throws std::invalid_argument for faults naming unknown tags.
Scene PrepareScene(const Scenario& scenario, const Faults& faults, int seed, double survey_noise_m,
                   double survey_noise_deg);
// The landmark map a run states (landmarks.yaml): the scene's surveyed, perturbed tag poses.
LandmarkMap SurveyedLandmarks(const Scene& scene);

// Writes the run. Throws std::runtime_error / std::invalid_argument with a clear message.
SimResult Simulate(const Scenario& scenario, const SimOptions& options);

}  // namespace tofslam::sim
