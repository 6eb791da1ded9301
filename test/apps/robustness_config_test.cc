// The robustness switches (issue 20 items 4-5): defaults on, YAML keys for every field, and a
// bad value is an InputError naming file:line and the field (odometry_consistency in the pipeline
// configuration, relocalization in the window and kf sections).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "apps/pipeline/pipeline_config.h"
#include "sensors/input_error.h"
#include "test/temp_dir.h"

namespace tofslam::pipeline {
namespace {

namespace fs = std::filesystem;

std::string WriteConfig(const std::string& name, const std::string& text) {
  static const fs::path dir = testing::MakeTempDir("robustness-config");
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// The message of the InputError LoadPipelineConfig throws ("" when none).
std::string LoadError(const std::string& path, PipelineConfig* c) {
  try {
    LoadPipelineConfig(path, c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RobustnessConfig, DefaultsAreOn) {
  const PipelineConfig c;
  EXPECT_TRUE(c.odometry_consistency.enabled);
  EXPECT_GT(c.odometry_consistency.max_encoder_gap_s, 0.0);
  EXPECT_TRUE(c.estimator.window.relocalization.enabled);
  EXPECT_TRUE(c.estimator.kf.relocalization.enabled);
  EXPECT_EQ(c.Validate(), "");
}

TEST(RobustnessConfig, EveryKeyIsRead) {
  const std::string path =
      WriteConfig("all.yaml",
                  "odometry_consistency:\n"
                  "  enabled: false\n"
                  "  min_information_ratio: 0.25\n"
                  "  false_alarm_probability: 0.01\n"
                  "  inflation_factor: 100\n"
                  "  max_encoder_gap_s: 0.3\n"
                  "  max_guess_extrapolation_s: 2\n"
                  "window:\n"
                  "  relocalization: {enabled: false, min_tags: 3, min_keyframes_single_tag: 6,\n"
                  "                   agreement_m: 0.1, agreement_deg: 2, max_age_s: 5,\n"
                  "                   single_tag_max_correction_m: 1.5, max_lost_keyframes: 7}\n"
                  "kf:\n"
                  "  relocalization: {enabled: false, min_tags: 4}\n");
  PipelineConfig c;
  ASSERT_EQ(LoadError(path, &c), "");
  const frontend::OdometryConsistencyConfig& o = c.odometry_consistency;
  EXPECT_FALSE(o.enabled);
  EXPECT_DOUBLE_EQ(o.min_information_ratio, 0.25);
  EXPECT_DOUBLE_EQ(o.false_alarm_probability, 0.01);
  EXPECT_DOUBLE_EQ(o.inflation_factor, 100);
  EXPECT_DOUBLE_EQ(o.max_encoder_gap_s, 0.3);
  EXPECT_DOUBLE_EQ(o.max_guess_extrapolation_s, 2);
  const backend::RelocalizationConfig& w = c.estimator.window.relocalization;
  EXPECT_FALSE(w.enabled);
  EXPECT_EQ(w.min_tags, 3);
  EXPECT_EQ(w.min_keyframes_single_tag, 6);
  EXPECT_DOUBLE_EQ(w.agreement_m, 0.1);
  EXPECT_DOUBLE_EQ(w.agreement_deg, 2);
  EXPECT_DOUBLE_EQ(w.max_age_s, 5);
  EXPECT_DOUBLE_EQ(w.single_tag_max_correction_m, 1.5);
  EXPECT_EQ(w.max_lost_keyframes, 7);
  EXPECT_FALSE(c.estimator.kf.relocalization.enabled);
  EXPECT_EQ(c.estimator.kf.relocalization.min_tags, 4);
}

TEST(RobustnessConfig, BadValuesNameFileLineAndField) {
  struct Case {
    std::string yaml, expected;
  };
  const std::vector<Case> cases = {
      {"odometry_consistency:\n  min_information_ratio: -1\n",
       ":2: odometry_consistency.min_information_ratio"},
      {"odometry_consistency:\n  enabled: true\n  false_alarm_probability: 2\n",
       ":3: odometry_consistency.false_alarm_probability"},
      {"odometry_consistency:\n  inflation_factor: 0.5\n",
       ":2: odometry_consistency.inflation_factor"},
      {"odometry_consistency:\n  max_encoder_gap_s: -0.1\n",
       ":2: odometry_consistency.max_encoder_gap_s"},
      {"odometry_consistency:\n  max_guess_extrapolation_s: -2\n",
       ":2: odometry_consistency.max_guess_extrapolation_s"},
      {"odometry_consistency:\n  slip_gate: 3\n", "slip_gate"},
      {"window:\n  relocalization:\n    min_tags: 1\n", ":3: window.relocalization.min_tags"},
      {"window:\n  relocalization:\n    agreement_m: 0\n", ":3: window.relocalization.agreement_m"},
      {"kf:\n  relocalization:\n    agreement_deg: 200\n", ":3: kf.relocalization.agreement_deg"},
      {"kf:\n  relocalization:\n    min_keyframes_single_tag: 1\n",
       ":3: kf.relocalization.min_keyframes_single_tag"},
      {"kf:\n  relocalization:\n    max_age_s: -1\n", ":3: kf.relocalization.max_age_s"},
      {"window:\n  relocalization:\n    single_tag_max_correction_m: 0\n",
       ":3: window.relocalization.single_tag_max_correction_m"},
      {"window:\n  relocalization:\n    max_lost_keyframes: -1\n",
       ":3: window.relocalization.max_lost_keyframes"},
      {"kf:\n  relocalization:\n    enabled: maybe\n", ":3: kf.relocalization.enabled"},
      // Frontend keys of 2026-12-23 (ICP target resolution and refinement, crease test).
      {"use_landmarks: true\nicp_target_max_width_px: 8\n", ":2: icp_target_max_width_px"},
      {"icp_cloud:\n  max_surface_variation: 0.5\n", ":2: icp_cloud.max_surface_variation"},
      {"use_icp: true\nicp_refine_keyframes: maybe\n", ":2: icp_refine_keyframes"},
      {"icp_refine_max_deviation_m: 0\n", ":1: icp_refine_max_deviation_m"},
      {"use_icp: true\nicp_refine_max_deviation_deg: 200\n", ":2: icp_refine_max_deviation_deg"},
      {"icp:\n  kernel_cutoff_widths: -1\n", ":2: icp.kernel_cutoff_widths"},
      {"use_icp: true\nicp_window_from_footprint: sometimes\n", ":2: icp_window_from_footprint"},
      {"icp_cloud:\n  flying_pixel_next_to_no_return: 2\n",
       ":2: icp_cloud.flying_pixel_next_to_no_return"},
      {"tag_search:\n  skip_colour_without_tags: maybe\n",
       ":2: tag_search.skip_colour_without_tags"},
  };
  int i = 0;
  for (const Case& k : cases) {
    const std::string path = WriteConfig("bad" + std::to_string(i++) + ".yaml", k.yaml);
    PipelineConfig c;
    const std::string err = LoadError(path, &c);
    const std::string expected = k.expected[0] == ':' ? path + k.expected : k.expected;
    EXPECT_NE(err.find(expected), std::string::npos) << k.yaml << " -> " << err;
    EXPECT_EQ(err.rfind(path + ":", 0), 0u) << err;
  }
}

}  // namespace
}  // namespace tofslam::pipeline
