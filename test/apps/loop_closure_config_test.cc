// The `loop_closure` section of the pipeline config: defaults (on in window mode), every key read,
// and a bad value reported as file:line of that value with the field's name.
#include <gtest/gtest.h>

#include <fstream>

#include "apps/pipeline/pipeline_config.h"
#include "sensors/input_error.h"
#include "test/sensors/test_run_fixture.h"

namespace tofslam::pipeline {
namespace {

std::string WriteYaml(const std::string& text) {
  const std::string path = testing::MakeTempDir("loopcfg") + "/config.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(LoopClosureConfig, DefaultsOnAndEveryKeyRead) {
  PipelineConfig c;
  EXPECT_TRUE(c.loop_closure.detector.enabled);
  EXPECT_EQ(c.loop_closure.min_keyframes_between_closures, 10);
  EXPECT_EQ(c.Validate(), "");
  LoadPipelineConfig(
      WriteYaml("loop_closure:\n"
                "  enabled: false\n"
                "  min_overlap: 0.6\n"
                "  stage_max_correspondence_m: [0.5, 0.1]\n"
                "  inject_false_loop_at_keyframe: 30\n"
                "  min_keyframes_between_closures: 4\n"
                "  graph: {switch_prior_sigma: 2.0}\n"
                "  appearance: {enabled: false, max_features: 500, shortlist_size: 0,\n"
                "               shortlist_max_distance_bits: 40}\n"),
      &c);
  EXPECT_FALSE(c.loop_closure.detector.enabled);
  EXPECT_DOUBLE_EQ(c.loop_closure.detector.min_overlap, 0.6);
  EXPECT_EQ(c.loop_closure.detector.stage_max_correspondence_m, (std::vector<double>{0.5, 0.1}));
  EXPECT_EQ(c.loop_closure.inject_false_loop_at_keyframe, 30);
  EXPECT_EQ(c.loop_closure.min_keyframes_between_closures, 4);
  EXPECT_DOUBLE_EQ(c.loop_closure.graph.switch_prior_sigma, 2.0);
  EXPECT_FALSE(c.loop_closure.appearance.enabled);
  EXPECT_EQ(c.loop_closure.appearance.max_features, 500);
  EXPECT_EQ(c.loop_closure.appearance.shortlist_size, 0);
  EXPECT_EQ(c.loop_closure.appearance.shortlist_max_distance_bits, 40);
}

void ExpectError(const std::string& yaml, const std::string& where, const std::string& field) {
  const std::string path = WriteYaml(yaml);
  PipelineConfig c;
  try {
    LoadPipelineConfig(path, &c);
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ":" + where + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(field), std::string::npos) << what;
  }
}

TEST(LoopClosureConfig, BadValuesNameFileLineAndField) {
  ExpectError("mode: window\nloop_closure:\n  max_candidates: 2\n  min_overlap: 1.5\n", "4",
              "loop_closure.min_overlap");
  ExpectError("loop_closure:\n  drift_m_per_m: -0.1\n", "2", "loop_closure.drift_m_per_m");
  ExpectError("loop_closure:\n  yaw_steps: 3\n  graph:\n    switch_prior_sigma: 0\n", "4",
              "loop_closure.graph.switch_prior_sigma");
  ExpectError("loop_closure:\n  inject_false_loop_at_keyframe: -5\n", "2",
              "loop_closure.inject_false_loop_at_keyframe");
  ExpectError("loop_closure:\n  min_keyframes_between_closures: 0\n", "2",
              "loop_closure.min_keyframes_between_closures");
  ExpectError("loop_closure:\n  no_such_key: 1\n", "2", "no_such_key");
  ExpectError("loop_closure:\n  appearance:\n    max_ratio: 2\n", "3",
              "loop_closure.appearance.max_ratio");
  ExpectError("loop_closure:\n  appearance:\n    enabled: true\n    shortlist_size: -2\n", "4",
              "loop_closure.appearance.shortlist_size");
  ExpectError("loop_closure:\n  enabled: maybe\n", "2", "enabled");
}

}  // namespace
}  // namespace tofslam::pipeline
