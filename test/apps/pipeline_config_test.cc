// The pipeline config's one field list: report.json's "config" reads back as a config file to an
// equal struct, every key of a generated full config parses, --set goes through the same strict
// reader, and a bad value names the file and line of its section.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "apps/pipeline/config_json.h"
#include "apps/pipeline/pipeline_config_fields.h"
#include "sensors/input_error.h"
#include "test/temp_dir.h"

namespace tofslam::pipeline {
namespace {

namespace fs = std::filesystem;

std::string WriteTemp(const std::string& name, const std::string& text) {
  static const fs::path dir = testing::MakeTempDir("config");
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// Counts the leaves (fields) of a JSON object.
int CountLeaves(const nlohmann::json& j) {
  if (!j.is_object()) return 1;
  int n = 0;
  for (const auto& [k, v] : j.items()) n += CountLeaves(v);
  return n;
}

TEST(PipelineConfig, ReportConfigReloadsToAnEqualStruct) {
  PipelineConfig c;
  c.mode = backend::EstimatorMode::kKf;
  c.icp.max_iterations = 17;
  c.icp.kernel = frontend::RobustKernel::kTukey;
  c.icp.selection.budget = 600;
  c.tag_detection = frontend::TagDetectionPolicy::kAlways;
  c.landmark_observer.refine.ransac.seed = 7;
  c.landmark_observer.covariance.corner_sigma_px = 0.7;
  c.estimator.window.landmark_loss.type = backend::RobustLoss::kHuber;
  c.estimator.kf.icp_gate_chi2 = 12.5;
  c.map.resolution_m = 0.1;
  c.icp_cloud.noise_sigma_at_ref_m = 0.01;
  const nlohmann::json written = ConfigToJson(c);
  PipelineConfig back;
  LoadPipelineConfig(WriteTemp("report_config.yaml", written.dump(2)), &back);
  EXPECT_EQ(ConfigToJson(back), written);
  EXPECT_EQ(back.icp.kernel, frontend::RobustKernel::kTukey);
  EXPECT_EQ(back.landmark_observer.refine.ransac.seed, 7u);
  const PipelineConfig defaults;
  EXPECT_NE(ConfigToJson(defaults), written);
}

TEST(PipelineConfig, GeneratedFullConfigHasEveryKeyAndParses) {
  const PipelineConfig defaults;
  const nlohmann::json full = ConfigToJson(defaults);
  // Sections the README promises can be set, including those the old loader skipped.
  for (const char* k : {"keyframes", "wheel_odometry", "icp_cloud", "icp", "tags",
                        "landmark_observer", "map", "window", "kf"}) {
    EXPECT_TRUE(full.contains(k)) << k;
  }
  EXPECT_TRUE(full["landmark_observer"]["refine"]["ransac"].contains("inlier_threshold_m"));
  EXPECT_TRUE(full["icp"].contains("weak_direction_min_points"));
  EXPECT_TRUE(full["tags"].contains("max_hamming"));
  EXPECT_GT(CountLeaves(full), 130);
  PipelineConfig parsed;
  EXPECT_NO_THROW(LoadPipelineConfig(WriteTemp("full.yaml", full.dump(2)), &parsed));
  EXPECT_EQ(ConfigToJson(parsed), full);
}

TEST(PipelineConfig, SetOverridesOneFieldThroughTheStrictReader) {
  PipelineConfig c;
  ApplyPipelineOverride("icp.max_iterations=7", &c);
  ApplyPipelineOverride("window.icp_loss.scale_sigma=3.5", &c);
  ApplyPipelineOverride("tag_detection=always", &c);
  ApplyPipelineOverride("use_icp=false", &c);
  EXPECT_EQ(c.icp.max_iterations, 7);
  EXPECT_DOUBLE_EQ(c.estimator.window.icp_loss.scale_sigma, 3.5);
  EXPECT_EQ(c.tag_detection, frontend::TagDetectionPolicy::kAlways);
  EXPECT_FALSE(c.use_icp);
  auto message = [&](const std::string& kv) {
    try {
      ApplyPipelineOverride(kv, &c);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("icp.max_iterationz=3").find("icp.max_iterationz: unknown key"),
            std::string::npos);
  EXPECT_NE(message("icp.max_iterations=many").find("expected an integer"), std::string::npos);
  EXPECT_NE(message("tag_detection=sometimes").find("expected one of predicted, always"),
            std::string::npos);
  EXPECT_NE(message("icp.max_iterations").find("expected key.path=value"), std::string::npos);
  EXPECT_NE(message("keyframes.min_translation_m=-1").find("min_translation_m"), std::string::npos);
}

TEST(PipelineConfig, BadSectionValueNamesFileAndLine) {
  const std::string path = WriteTemp("bad.yaml",
                                     "mode: window\nicp_cloud:\n  decimation: 2\nkeyframes:\n"
                                     "  min_translation_m: -0.5\n");
  PipelineConfig c;
  try {
    LoadPipelineConfig(path, &c);
    FAIL() << "accepted a negative keyframe distance";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5) << e.what();
    EXPECT_NE(std::string(e.what()).find("keyframes.min_translation_m"), std::string::npos)
        << e.what();
  }
  const std::string unknown =
      WriteTemp("unknown.yaml", "landmark_observer:\n  refine:\n    regoin_scale: 2\n");
  try {
    LoadPipelineConfig(unknown, &c);
    FAIL() << "accepted an unknown key";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("landmark_observer.refine.regoin_scale: unknown key"),
              std::string::npos)
        << e.what();
  }
  // The tag detector's contrast floor: read, and out of 0..255 grey levels refused at its line.
  PipelineConfig floor;
  LoadPipelineConfig(WriteTemp("floor.yaml", "tags:\n  min_white_black_diff: 30\n"), &floor);
  EXPECT_EQ(floor.tags.min_white_black_diff, 30);
  try {
    LoadPipelineConfig(
        WriteTemp("floor_bad.yaml", "mode: window\ntags:\n  min_white_black_diff: 300\n"), &floor);
    FAIL() << "accepted a contrast floor of 300 grey levels";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("min_white_black_diff"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tofslam::pipeline
