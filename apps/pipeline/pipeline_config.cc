#include "apps/pipeline/pipeline_config.h"

#include "apps/pipeline/pipeline_config_fields.h"
#include "sensors/input_error.h"

namespace tofslam::pipeline {

std::string PipelineConfig::Validate() const {
  if (mode != "window" && mode != "kf" && mode != "odometry" && mode != "icp") {
    return "mode must be window, kf, odometry or icp (got '" + mode + "')";
  }
  std::string e = KeyframeFrontendConfig::Validate();
  if (!e.empty()) return e;
  e = map.Validate();
  if (!e.empty()) return "map: " + e;
  e = estimator.window.Validate();
  if (!e.empty()) return e;
  e = estimator.kf.Validate();
  if (!e.empty()) return e;
  return "";
}

void LoadPipelineConfig(const std::string& path, PipelineConfig* c) {
  ReadConfigFile(path, c);
  const std::string err = c->Validate();
  if (!err.empty()) throw InputError(path, 0, err);
}

void ApplyPipelineOverride(const std::string& key_value, PipelineConfig* c) {
  ApplyConfigOverride(key_value, c);
  const std::string err = c->Validate();
  if (!err.empty()) throw InputError("--set " + key_value, 0, err);
}

}  // namespace tofslam::pipeline
