// slam_live's sim:SCENARIO source: the simulator writes the scenario's run (seeded, with ground
// truth) into OUT/sim_run first -- corridor_loop renders in well under a minute -- and slam_live
// then replays it at sensor rate, so the live pipeline sees frames exactly when a robot's
// sensors would deliver them.
#pragma once

#include <string>

namespace tofslam::pipeline {

// Returns the run directory. Throws with the simulator's message on failure.
std::string SimulateForLive(const std::string& scenario, int seed, const std::string& out_dir);

}  // namespace tofslam::pipeline
