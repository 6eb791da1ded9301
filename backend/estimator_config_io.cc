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

// `relocalization:` inside `window:` or `kf:`; an invalid value fails at its own line.
void ReadRelocalization(YamlObject& parent, const std::string& prefix, RelocalizationConfig* c) {
  if (!parent.Has("relocalization")) {
    parent.MarkUsed("relocalization");
    return;
  }
  YamlObject o = parent.Child("relocalization");
  o.Get("enabled", &c->enabled);
  o.Get("min_tags", &c->min_tags);
  o.Get("min_keyframes_single_tag", &c->min_keyframes_single_tag);
  o.Get("agreement_m", &c->agreement_m);
  o.Get("agreement_deg", &c->agreement_deg);
  o.Get("max_age_s", &c->max_age_s);
  o.Get("single_tag_max_correction_m", &c->single_tag_max_correction_m);
  o.Get("max_lost_keyframes", &c->max_lost_keyframes);
  o.Finish();
  const std::string e = c->Validate(prefix);
  if (e.empty()) return;
  const std::string field = e.substr(prefix.size() + 1, e.find(':') - prefix.size() - 1);
  o.Fail(field, e.substr(e.find(':') + 2));
}

}  // namespace

void LoadEstimatorConfig(const std::string& yaml_path, EstimatorOptions* options) {
  EstimatorSections sections{options};
  ReadConfigFile(yaml_path, &sections);
}

}  // namespace tofslam::backend
