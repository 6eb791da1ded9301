#include "backend/estimator_config_io.h"

#include "backend/estimator_config_fields.h"

namespace tofslam::backend {
namespace {

// The document of an estimator-only file: just the two sections.
struct EstimatorSections {
  EstimatorOptions* options = nullptr;
};

template <class V>
void VisitFields(V& v, EstimatorSections& s) {
  VisitEstimatorSections(v, *s.options);
}

}  // namespace

void LoadEstimatorConfig(const std::string& yaml_path, EstimatorOptions* options) {
  EstimatorSections sections{options};
  ReadConfigFile(yaml_path, &sections);
}

}  // namespace tofslam::backend
