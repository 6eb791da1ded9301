// A short simulated corridor run, generated once per (seed, duration) and test process into a
// fresh temporary folder (the end-to-end tests of slam_offline and slam_live use it).
#pragma once

#include <map>
#include <string>
#include <utility>

#include "sensors/sim/simulator.h"
#include "test/temp_dir.h"

namespace tofslam::testing {

// corridor_loop with `seed`, its first `duration_s` seconds.
inline const std::string& SimulatedCorridor(uint32_t seed, double duration_s) {
  static std::map<std::pair<uint32_t, double>, std::string> runs;
  auto [it, inserted] = runs.try_emplace({seed, duration_s});
  if (inserted) {
    it->second = MakeTempDir("corridor") + "/corridor";
    sim::SimOptions o;
    o.seed = seed;
    o.out_dir = it->second;
    o.duration_s = duration_s;
    sim::Simulate(sim::LoadScenario(sim::ResolveScenarioPath("corridor_loop")), o);
  }
  return it->second;
}

}  // namespace tofslam::testing
