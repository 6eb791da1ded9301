// run.yaml <-> RunConfig. See datasets/README.md for the complete key list with units.
#pragma once

#include <string>

#include "sensors/calibration.h"

namespace YAML {
class Emitter;
}

namespace tofslam {

// Reads and validates run.yaml. Throws InputError("run.yaml:LINE: key: what is wrong").
RunConfig LoadRunConfig(const std::string& path);
// The YAML text of a config (every key, so the file documents itself).
std::string RunConfigToYaml(const RunConfig& config);
// Writes atomically.
void SaveRunConfig(const std::string& path, const RunConfig& config);
// Emits intrinsics as the map run.yaml's `intrinsics:` keys read (calibration tools' output).
void EmitIntrinsics(YAML::Emitter& out, const CameraIntrinsics& k);

}  // namespace tofslam
