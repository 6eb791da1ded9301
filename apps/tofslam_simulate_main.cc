// tofslam_simulate --scenario NAME|FILE.yaml --seed N --out DIR [--duration S] [--laps N]
// [faults...] Writes a run directory with ground truth (truth.yaml) from a simulated scenario.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <utility>

#include "sensors/interrupt_cleanup.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/simulator.h"

namespace {

// "a,b,c" -> numbers; false when the count differs.
bool ParseNumbers(const std::string& text, size_t count, std::vector<double>* out) {
  out->clear();
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      out->push_back(std::stod(item, &used));
      if (used != item.size()) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return out->size() == count;
}

// The command line: the simulator's options and the fault flags, one string per occurrence.
struct Args {
  std::string scenario_name, out_dir;
  tofslam::sim::SimOptions opt;
  std::vector<std::string> slips, gaps, moves, misids, kidnaps;
  bool no_rgb = false, no_noise = false;
};

void AddOptions(CLI::App& app, Args* a) {
  app.add_option("--scenario", a->scenario_name,
                 "bundled scenario name (corridor_loop, calibration_floor, chessboard, room) or a "
                 "scenario YAML file")
      ->required();
  app.add_option("--seed", a->opt.seed, "noise seed (the world does not depend on it)");
  app.add_option("--out", a->out_dir, "output run directory")->required();
  app.add_option("--duration", a->opt.duration_s, "stop after S seconds (default: whole scenario)")
      ->check(CLI::PositiveNumber);
  app.add_option("--laps", a->opt.laps,
                 "drive the scenario's closed path this many times (revisits for loop closing)")
      ->check(CLI::Range(1, 100));
  app.add_option("--threads", a->opt.threads, "colour rendering threads (default 2)")
      ->check(CLI::Range(1, 64));
  app.add_flag("--no-rgb", a->no_rgb, "do not render the colour camera");
  app.add_flag("--no-noise", a->no_noise, "exact sensor readings (debugging)");
  app.add_option("--slip-burst", a->slips, "wheel slip burst START_S,DURATION_S,FRACTION");
  app.add_option("--depth-gap", a->gaps, "no depth frames in START_S,DURATION_S");
  app.add_option("--move-landmark", a->moves,
                 "move tag ID in the world by DX,DY,DZ metres (landmarks.yaml keeps the old pose): "
                 "ID,DX,DY,DZ");
  app.add_option("--misidentify", a->misids, "render tag ID with another id: ID,RENDERED_ID");
  app.add_option("--kidnap", a->kidnaps,
                 "kidnap: at START_S the robot is lifted and carried DISTANCE_M along its path "
                 "(negative: back) during DURATION_S, encoders and cameras off: "
                 "START_S,DURATION_S,DISTANCE_M");
  app.add_option("--survey-noise-m", a->opt.survey_noise_m,
                 "perturb landmarks.yaml positions (sigma per axis, m)");
  app.add_option("--survey-noise-deg", a->opt.survey_noise_deg,
                 "perturb landmarks.yaml orientations (sigma per axis, degrees)");
}

// The fault flags as the simulator's extra faults; throws std::invalid_argument naming the flag.
tofslam::sim::Faults ParseFaults(const Args& a) {
  tofslam::sim::Faults f;
  std::vector<double> v;
  for (const std::string& s : a.slips) {
    if (!ParseNumbers(s, 3, &v))
      throw std::invalid_argument("--slip-burst '" + s + "': need START,DURATION,FRACTION");
    tofslam::sim::SlipBurst b;
    b.start_s = v[0];
    b.duration_s = v[1];
    b.fraction = v[2];
    f.slip_bursts.push_back(b);
  }
  for (const std::string& s : a.gaps) {
    if (!ParseNumbers(s, 2, &v))
      throw std::invalid_argument("--depth-gap '" + s + "': need START,DURATION");
    f.depth_gaps.push_back({v[0], v[1]});
  }
  for (const std::string& s : a.moves) {
    if (!ParseNumbers(s, 4, &v))
      throw std::invalid_argument("--move-landmark '" + s + "': need ID,DX,DY,DZ");
    f.moved_landmarks.push_back({static_cast<int>(v[0]), Eigen::Vector3d(v[1], v[2], v[3])});
  }
  for (const std::string& s : a.misids) {
    if (!ParseNumbers(s, 2, &v))
      throw std::invalid_argument("--misidentify '" + s + "': need ID,RENDERED_ID");
    f.misidentified_tags.push_back({static_cast<int>(v[0]), static_cast<int>(v[1])});
  }
  for (const std::string& s : a.kidnaps) {
    tofslam::sim::Kidnap k;
    if (!ParseNumbers(s, 3, &v))
      throw std::invalid_argument("--kidnap '" + s + "': need START,DURATION,DISTANCE");
    k.start_s = v[0];
    k.duration_s = v[1];
    k.distance_m = v[2];
    const std::string e = k.Validate();
    if (!e.empty()) throw std::invalid_argument("--kidnap '" + s + "': " + e);
    f.kidnaps.push_back(k);
  }
  return f;
}

int Run(Args a) {
  a.opt.extra_faults = ParseFaults(a);
  const std::string path = tofslam::sim::ResolveScenarioPath(a.scenario_name);
  if (path.empty()) {
    throw std::invalid_argument("scenario '" + a.scenario_name +
                                "' is neither a file nor a bundled scenario in " +
                                tofslam::sim::BundledScenarioDir());
  }
  const tofslam::sim::Scenario scenario = tofslam::sim::LoadScenario(path);
  a.opt.out_dir = a.out_dir;
  a.opt.write_rgb = !a.no_rgb;
  a.opt.sensor_noise = !a.no_noise;
  a.opt.progress = [](double fraction, const std::string& status) {
    std::fprintf(stderr, "\rsimulating: %5.1f %%  %s   ", 100.0 * fraction, status.c_str());
    std::fflush(stderr);
  };
  const tofslam::sim::SimResult r = tofslam::sim::Simulate(scenario, a.opt);
  std::fprintf(stderr, "\n");
  std::printf("wrote %s: %.1f s, %.1f m, %d encoder samples, %d depth frames, %d colour frames\n",
              a.out_dir.c_str(), r.duration_s, r.path_length_m, r.encoder_samples, r.depth_frames,
              r.color_frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Simulate a tofslam run (ToF depth + amplitude, colour, wheel encoders, tags)"};
  Args a;
  AddOptions(app, &a);
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(std::move(a));
  } catch (const std::exception& e) {
    std::cerr << "\ntofslam_simulate: " << e.what() << "\n";
    return 1;
  }
}
