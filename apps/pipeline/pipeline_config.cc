#include "apps/pipeline/pipeline_config.h"

#include "apps/pipeline/pipeline_config_fields.h"
#include "sensors/input_error.h"
#include "sensors/landmark_map.h"

namespace tofslam::pipeline {

std::string PipelineConfig::Validate() const {
  if (!IsAprilTagFamilyName(tags.family)) {
    return "tags: unknown tag family '" + tags.family + "'";
  }
  std::string e = KeyframeFrontendConfig::Validate();
  if (!e.empty()) return e;
  e = map.Validate();
  if (!e.empty()) return "map: " + e;
  e = grid.Validate();
  if (!e.empty()) return "grid: " + e;
  e = estimator.window.Validate();
  if (!e.empty()) return e;
  e = loop_closure.Validate();
  if (!e.empty()) return "loop_closure." + e;
  e = estimator.kf.Validate();
  if (!e.empty()) return e;
  return "";
}

void LoadPipelineConfig(const std::string& path, PipelineConfig* c) {
  YamlObject root(LoadYamlFile(path), path);
  YamlFieldReader reader(root);
  VisitFields(reader, *c);
  root.Finish();
  const std::string err = c->Validate();
  if (!err.empty()) {
    // The message starts with the section ("map: ...", "keyframes.min_...", "mode ..."): name
    // the line of that key (the first line when it is not in the file).
    const std::string key = err.substr(0, err.find_first_of(" .:"));
    throw InputError(path, root.Has(key) ? root.LineOf(key) : 1, err);
  }
}

void ApplyPipelineOverride(const std::string& key_value, PipelineConfig* c) {
  ApplyConfigOverride(key_value, c);
  const std::string err = c->Validate();
  if (!err.empty()) throw InputError("--set " + key_value, 0, err);
}

}  // namespace tofslam::pipeline
