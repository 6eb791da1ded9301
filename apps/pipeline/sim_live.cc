#include "apps/pipeline/sim_live.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "sensors/atomic_file.h"
#include "sensors/sim/simulator.h"

namespace tofslam::pipeline {

std::string SimulateForLive(const std::string& scenario, int seed, const std::string& out_dir) {
  const std::string path = sim::ResolveScenarioPath(scenario);
  if (path.empty()) throw std::invalid_argument("sim:" + scenario + ": no such scenario");
  EnsureDirectory(out_dir);
  const std::string run_dir = (std::filesystem::path(out_dir) / "sim_run").string();
  std::error_code ec;
  std::filesystem::remove_all(run_dir, ec);
  sim::SimOptions options;
  options.seed = seed;
  options.out_dir = run_dir;
  options.progress = [](double f, const std::string&) {
    std::fprintf(stderr, "\rslam_live: simulating %5.1f%%", 100.0 * f);
  };
  sim::Simulate(sim::LoadScenario(path), options);
  std::fprintf(stderr, "\n");
  return run_dir;
}

}  // namespace tofslam::pipeline
