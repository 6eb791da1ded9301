// The run-directory reader: a valid run streams in time order with lazy images, and every kind of
// bad input produces "file:line: what is wrong" (one test per case).
#include "sensors/io/run_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "sensors/input_error.h"
#include "sensors/io/run_config_io.h"
#include "test_run_fixture.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::WriteAll;
using testing::WriteTinyRun;

// Runs `f` and checks that it throws an InputError whose message contains every needle.
template <typename F>
void ExpectInputError(F f, const std::vector<std::string>& needles) {
  try {
    f();
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    for (const std::string& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
          << "message '" << e.what() << "' lacks '" << n << "'";
    }
  }
}

void Replace(const std::string& path, const std::string& from, const std::string& to) {
  std::string s = ReadAll(path);
  const size_t pos = s.find(from);
  ASSERT_NE(pos, std::string::npos) << from << " not in " << path;
  s.replace(pos, from.size(), to);
  WriteAll(path, s);
}

std::string NthDataLine(const std::string& path, int n) {  // n-th non-comment line
  std::ifstream in(path);
  std::string line;
  int k = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (k++ == n) return line;
  }
  return "";
}

TEST(RunReader, ValidRunStreamsEventsInTimeOrder) {
  const std::string dir = WriteTinyRun("valid");
  const RunReader run = RunReader::Open(dir);
  EXPECT_EQ(run.depth().size(), 10u);
  EXPECT_EQ(run.amplitude().size(), 10u);
  EXPECT_EQ(run.rgb().size(), 10u);
  EXPECT_EQ(run.encoders().size(), 100u);
  EXPECT_EQ(run.groundtruth().size(), 101u);
  ASSERT_TRUE(run.landmarks().has_value());
  EXPECT_EQ(run.landmarks()->tags.size(), 1u);
  EXPECT_NEAR(run.config().T_base_cam.translation().y(), 0.2, 1e-12);
  ASSERT_EQ(run.events().size(), 120u);
  for (size_t i = 1; i < run.events().size(); ++i) {
    EXPECT_LE(run.events()[i - 1].stamp, run.events()[i].stamp);
  }
  const DepthFrame f = run.LoadDepthFrame(3);
  EXPECT_EQ(f.depth.width, 8);
  EXPECT_EQ(f.depth.at(2, 2), 1003);
  EXPECT_EQ(f.amplitude.at(0, 0), 100);
  EXPECT_EQ(run.LoadColor(0).image.width, 8);
}

// Ground truth of the base (x = 0.01 t / 0.01 s) carried to the camera by T_base_cam (0.1, 0.2,
// 0.3), interpolated between samples and clamped outside them; no ground truth: nullopt.
TEST(RunReader, GroundTruthCameraPoseAtAnyStamp) {
  const RunReader run = RunReader::Open(WriteTinyRun("gt_camera"));
  const std::optional<Eigen::Isometry3d> T = GroundTruthCameraAt(run, 0.255);
  ASSERT_TRUE(T.has_value());
  EXPECT_LT((T->translation() - Eigen::Vector3d(0.255 + 0.1, 0.2, 0.3)).norm(), 1e-9);
  EXPECT_LT(
      (GroundTruthCameraAt(run, 5.0)->translation() - Eigen::Vector3d(1.0 + 0.1, 0.2, 0.3)).norm(),
      1e-9);
  EXPECT_LT((GroundTruthCameraAt(run, -1.0)->translation() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(),
            1e-9);

  const std::string dir = testing::MakeTempDir("no_gt");
  RunWriter w(dir, testing::SmallConfig());
  DepthFrame f;
  f.stamp = 0.1;
  f.depth = ImageU16(8, 6, 1000);
  w.AddDepth(f);
  w.Close();
  EXPECT_FALSE(GroundTruthCameraAt(RunReader::Open(dir), 0.1).has_value());
}

TEST(RunReader, ConfigRoundTripsThroughYaml) {
  RunConfig c = testing::SmallConfig();
  c.wheels.model = WheelModelType::kAckermann;
  c.wheels.wheelbase_m = 0.9;
  c.T_cam_rgb = Eigen::Translation3d(0.014, 0.064, 0.071) *
                Eigen::AngleAxisd(0.001, Eigen::Vector3d(0.3, 0.5, -0.1).normalized());
  const std::string dir = testing::MakeTempDir("cfg");
  SaveRunConfig(dir + "/run.yaml", c);
  const RunConfig b = LoadRunConfig(dir + "/run.yaml");
  EXPECT_EQ(b.wheels.model, WheelModelType::kAckermann);
  EXPECT_DOUBLE_EQ(b.wheels.wheelbase_m, 0.9);
  EXPECT_LT((b.T_cam_rgb.matrix() - c.T_cam_rgb.matrix()).norm(), 1e-9);
  EXPECT_EQ(b.tof.intrinsics.width_px, 8);
  EXPECT_NEAR(b.tof.UnambiguousRangeM(), 7.49, 0.01);
}

TEST(RunReaderErrors, MissingRunDirectory) {
  ExpectInputError([] { RunReader::Open("/nonexistent/run"); },
                   {"/nonexistent/run:0:", "does not exist"});
}

TEST(RunReaderErrors, EmptyRun) {
  const std::string dir = testing::MakeTempDir("empty");
  SaveRunConfig(dir + "/run.yaml", testing::SmallConfig());
  ExpectInputError([&] { RunReader::Open(dir); }, {"depth.txt:0:", "empty run"});
  WriteAll(dir + "/depth.txt", "# nothing\n");
  ExpectInputError([&] { RunReader::Open(dir); }, {"depth.txt:1:", "lists no images"});
}

// Issue 18 items 12, 13: silent accepts and misleading messages of run directories.
TEST(RunReaderErrors, EmptyIndexNextToOdometryIsAnError) {
  const std::string dir = WriteTinyRun("emptyidx");
  WriteAll(dir + "/depth.txt", "");
  fs::remove(dir + "/amplitude.txt");
  ExpectInputError([&] { RunReader::Open(dir); }, {"depth.txt:1:", "lists no images"});
}

TEST(RunReaderErrors, FolderWithoutRunYamlIsNotTakenForTum) {
  const std::string dir = WriteTinyRun("notum");
  fs::remove(dir + "/run.yaml");
  fs::remove(dir + "/rgb.txt");
  ExpectInputError([&] { RunReader::Open(dir); }, {"run.yaml:0:", "not a run directory"});
}

TEST(RunReaderErrors, RunYamlThatIsADirectory) {
  const std::string dir = WriteTinyRun("yamldir");
  fs::remove(dir + "/run.yaml");
  fs::create_directory(dir + "/run.yaml");
  ExpectInputError([&] { RunReader::Open(dir); }, {"run.yaml:0:", "is a directory"});
}

TEST(RunReaderErrors, RunYamlSemanticErrorsNameTheLine) {
  const std::string dir = WriteTinyRun("yamlline");
  const std::string good = ReadAll(dir + "/run.yaml");
  // Duplicate key, non-scalar key, absurd focal length, unknown counter width.
  WriteAll(dir + "/run.yaml", "name: a\nname: b\n" + good.substr(good.find("groundtruth_frame")));
  ExpectInputError([&] { RunReader::Open(dir); }, {"run.yaml:2:", "name: duplicate key"});
  WriteAll(dir + "/run.yaml", "? [1, 2]\n: x\n" + good);
  ExpectInputError([&] { RunReader::Open(dir); }, {"run.yaml:1:", "a key must be a plain name"});
  WriteAll(dir + "/run.yaml",
           std::regex_replace(good, std::regex("fx_px: [0-9.]+"), "fx_px: 100000"));
  try {
    RunReader::Open(dir);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_GT(e.line(), 0) << e.what();
    EXPECT_NE(std::string(e.what()).find("field of view"), std::string::npos) << e.what();
  }
  WriteAll(dir + "/run.yaml",
           std::regex_replace(good, std::regex("counter_bits: 64"), "counter_bits: 7"));
  ExpectInputError([&] { RunReader::Open(dir); }, {"counter_bits must be in 8..64"});
}

TEST(RunReaderErrors, UnparsableNumber) {
  const std::string dir = WriteTinyRun("nan");
  Replace(dir + "/odometry.txt", "0.050000 50 55", "0.050000 5x0 55");
  ExpectInputError([&] { RunReader::Open(dir); },
                   {"odometry.txt:7:", "field left_ticks: '5x0' is not an integer"});
}

TEST(RunReaderErrors, StampGoesBackwards) {
  const std::string dir = WriteTinyRun("backwards");
  Replace(dir + "/depth.txt", "0.305000 depth", "0.105000 depth");
  ExpectInputError([&] { RunReader::Open(dir); },
                   {"depth.txt:5:", "stamp 0.105000 does not increase"});
}

TEST(RunReaderErrors, ListedImageMissing) {
  const std::string dir = WriteTinyRun("missing");
  fs::remove(dir + "/depth/0.405000.png");
  ExpectInputError([&] { RunReader::Open(dir); },
                   {"depth.txt:6:", "listed image 'depth/0.405000.png' is missing"});
}

TEST(RunReaderErrors, CorruptPng) {
  const std::string dir = WriteTinyRun("corrupt");
  std::string png = ReadAll(dir + "/depth/0.205000.png");
  for (size_t i = 40; i < png.size() - 20; ++i) png[i] = static_cast<char>(png[i] ^ 0x5a);
  WriteAll(dir + "/depth/0.205000.png", png);
  const RunReader run = RunReader::Open(dir);
  ExpectInputError([&] { run.LoadDepthFrame(2); }, {"depth.txt:4:", "0.205000.png:0:", "corrupt"});
}

TEST(RunReaderErrors, TruncatedPng) {
  const std::string dir = WriteTinyRun("truncated");
  const std::string png = ReadAll(dir + "/depth/0.205000.png");
  WriteAll(dir + "/depth/0.205000.png", png.substr(0, png.size() / 2));
  const RunReader run = RunReader::Open(dir);
  ExpectInputError([&] { run.LoadDepthFrame(2); }, {"depth.txt:4:", "truncated PNG"});
}

TEST(RunReaderErrors, DepthWithWrongBitDepth) {
  const std::string dir = WriteTinyRun("bitdepth");
  cv::imwrite(dir + "/depth/0.005000.png", cv::Mat(6, 8, CV_8UC1, cv::Scalar(7)));
  const RunReader run = RunReader::Open(dir);
  ExpectInputError([&] { run.LoadDepthFrame(0); },
                   {"depth.txt:2:", "must be 16-bit single-channel, found 8-bit"});
}

TEST(RunReaderErrors, DepthWithWrongSize) {
  const std::string dir = WriteTinyRun("size");
  cv::imwrite(dir + "/depth/0.005000.png", cv::Mat(5, 8, CV_16UC1, cv::Scalar(7)));
  const RunReader run = RunReader::Open(dir);
  ExpectInputError([&] { run.LoadDepthFrame(0); }, {"depth.txt:2:", "is 8x5, expected 8x6"});
}

TEST(RunReaderErrors, UnknownOrMistypedYamlKey) {
  const std::string dir = WriteTinyRun("yamlkey");
  Replace(dir + "/run.yaml", "fx_px:", "fxx_px:");
  ExpectInputError([&] { RunReader::Open(dir); },
                   {"run.yaml:", "tof.intrinsics.fxx_px: unknown key"});
}

TEST(RunReaderErrors, YamlValueOfWrongType) {
  const std::string dir = WriteTinyRun("yamltype");
  Replace(dir + "/run.yaml", "rate_hz: 10", "rate_hz: ten");
  ExpectInputError([&] { RunReader::Open(dir); }, {"run.yaml:", "rate_hz: expected a number"});
}

TEST(RunReaderErrors, MissingCalibrationSection) {
  const std::string dir = WriteTinyRun("notof");
  Replace(dir + "/run.yaml", "tof:", "tofx:");
  ExpectInputError([&] { RunReader::Open(dir); }, {"run.yaml:1:", "tof: missing key"});
}

TEST(RunReaderErrors, NonUnitQuaternionInYaml) {
  const std::string dir = WriteTinyRun("quat");
  std::string yaml = ReadAll(dir + "/run.yaml");
  const size_t pos = yaml.find("quaternion_xyzw: [0, 0, 0, 1]");
  ASSERT_NE(pos, std::string::npos) << yaml;
  yaml.replace(pos, 29, "quaternion_xyzw: [0, 0, 0, 2]");
  WriteAll(dir + "/run.yaml", yaml);
  ExpectInputError([&] { RunReader::Open(dir); },
                   {"run.yaml:", "T_base_cam.quaternion_xyzw: quaternion has norm 2.000000"});
}

TEST(RunReaderErrors, NanQuaternionInGroundTruth) {
  const std::string dir = WriteTinyRun("gtnan");
  const std::string line = NthDataLine(dir + "/groundtruth.txt", 2);
  std::string bad = line.substr(0, line.rfind(' ')) + " nan";
  Replace(dir + "/groundtruth.txt", line, bad);
  ExpectInputError([&] { RunReader::Open(dir); }, {"groundtruth.txt:5:", "field qw"});
}

TEST(RunReaderErrors, MalformedYaml) {
  const std::string dir = WriteTinyRun("yamlsyntax");
  WriteAll(dir + "/run.yaml", "tof:\n  intrinsics: [1, 2\n");
  ExpectInputError([&] { RunReader::Open(dir); }, {"run.yaml:", "invalid YAML"});
}

TEST(RunReaderErrors, AmplitudeStampsMustMatchDepth) {
  const std::string dir = WriteTinyRun("amp");
  Replace(dir + "/amplitude.txt", "0.305000 amplitude", "0.306000 amplitude");
  ExpectInputError([&] { RunReader::Open(dir); },
                   {"amplitude.txt:5:", "differs from the depth frame's 0.305000"});
}

TEST(RunReader, TumFolderWithoutRunYamlUsesKinectDefaults) {
  const std::string dir = WriteTinyRun("tum");
  fs::remove(dir + "/run.yaml");
  fs::remove(dir + "/odometry.txt");
  fs::remove(dir + "/amplitude.txt");
  RunOpenOptions opts;
  CameraIntrinsics k = CameraIntrinsics::KinectDefault();
  k.width_px = 8;
  k.height_px = 6;
  opts.intrinsics = k;
  const RunReader run = RunReader::Open(dir, opts);
  EXPECT_FALSE(run.has_run_yaml());
  EXPECT_EQ(run.config().groundtruth_frame, GroundTruthFrame::kCamera);
  EXPECT_DOUBLE_EQ(run.config().tof.depth_scale_per_m, 5000.0);
  EXPECT_DOUBLE_EQ(run.config().tof.intrinsics.fx_px, 525.0);
  EXPECT_EQ(run.LoadDepthFrame(0).depth.width, 8);
}

TEST(RunInfoApp, SummarizesValidRunAndFailsOnInvalid) {
  const std::string bin = std::string(TOFSLAM_BIN_DIR) + "/run_info";
  if (!fs::exists(bin)) GTEST_SKIP() << "run_info not built at " << bin;
  const std::string dir = WriteTinyRun("runinfo");
  const std::string out = dir + "/out.txt";
  ASSERT_EQ(std::system((bin + " " + dir + " > " + out + " 2>&1").c_str()), 0);
  const std::string text = ReadAll(out);
  EXPECT_NE(text.find("depth"), std::string::npos) << text;
  EXPECT_NE(text.find("10 msgs"), std::string::npos) << text;
  EXPECT_NE(text.find("path length 1.000 m"), std::string::npos) << text;
  Replace(dir + "/depth.txt", "0.305000 depth", "0.105000 depth");
  const std::string err = dir + "/err.txt";
  EXPECT_NE(std::system((bin + " " + dir + " > /dev/null 2> " + err).c_str()), 0);
  EXPECT_NE(ReadAll(err).find("depth.txt:5: stamp 0.105000 does not increase"), std::string::npos);
}

}  // namespace
}  // namespace tofslam
