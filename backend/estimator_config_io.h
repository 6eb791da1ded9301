// YAML loader for a file holding only the estimator sections, `window:` and `kf:` (their keys are
// the field lists of backend/estimator_config_fields.h). A missing key keeps the default; an
// unknown key or an invalid value is an InputError naming file:line and the field.
#pragma once

#include <string>

#include "backend/estimator.h"

namespace tofslam::backend {

void LoadEstimatorConfig(const std::string& yaml_path, EstimatorOptions* options);

}  // namespace tofslam::backend
