// End to end: the simulator writes runs that RunReader accepts for every scenario, with a
// truth.yaml that LoadSimTruth reads back; the same seed gives the same bytes, a different seed
// changes the noise but not the world; faults show up where asked; bad scenarios are clear errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "sensors/input_error.h"
#include "sensors/io/run_reader.h"
#include "sensors/sim/scenario.h"
#include "sensors/sim/sim_truth.h"
#include "sensors/sim/simulator.h"
#include "test/temp_dir.h"

namespace tofslam::sim {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  return testing::MakeTempDir("sim-" + name) + "/run";  // the simulator makes the run folder
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::map<std::string, std::string> AllFiles(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = Slurp(e.path());
  }
  return out;
}

// A bundled scenario with a small colour camera, to keep the tests fast (also under ASan).
Scenario Load(const std::string& name) {
  Scenario sc = LoadScenario(std::string(TOFSLAM_DATASETS) + "/scenarios/" + name + ".yaml");
  sc.rgb.intrinsics = IntrinsicsFromFov(160, 120, sc.rgb.intrinsics.HorizontalFovRad());
  return sc;
}

SimResult RunSim(const Scenario& sc, const std::string& dir, int seed, double duration,
                 const Faults& faults = {}) {
  SimOptions opt;
  opt.seed = seed;
  opt.out_dir = dir;
  opt.duration_s = duration;
  opt.extra_faults = faults;
  return Simulate(sc, opt);
}

TEST(SimRun, SameSeedSameBytesDifferentSeedOnlyNoise) {
  const Scenario sc = Load("room");
  const std::string a = TempDir("a"), b = TempDir("b"), c = TempDir("c");
  RunSim(sc, a, 3, 1.0);
  RunSim(sc, b, 3, 1.0);
  RunSim(sc, c, 4, 1.0);
  const auto fa = AllFiles(a), fb = AllFiles(b), fc = AllFiles(c);
  ASSERT_GT(fa.size(), 40u);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between two runs with one seed";
  }
  // Different seed: same world, path and calibration; different sensor noise.
  for (const char* same :
       {"groundtruth.txt", "landmarks.yaml", "run.yaml", "depth.txt", "rgb.txt"}) {
    EXPECT_TRUE(fa.at(same) == fc.at(same)) << same;
  }
  EXPECT_FALSE(fa.at("odometry.txt") == fc.at("odometry.txt"));
  int depth_differs = 0;
  for (const auto& [name, bytes] : fa) {
    if (name.rfind("depth/", 0) == 0 && bytes != fc.at(name)) ++depth_differs;
  }
  EXPECT_GT(depth_differs, 15);
  // The noise-free part of the world agrees: no-noise renders of both seeds are identical.
  SimOptions exact;
  exact.sensor_noise = false;
  exact.duration_s = 0.3;
  exact.seed = 3;
  exact.out_dir = TempDir("d");
  Simulate(sc, exact);
  exact.seed = 4;
  const std::string e2 = exact.out_dir;
  exact.out_dir = TempDir("e");
  Simulate(sc, exact);
  const auto fd = AllFiles(e2), fe = AllFiles(exact.out_dir);
  for (const auto& [name, bytes] : fd) {
    if (name == "truth.yaml") continue;  // records the seed
    EXPECT_TRUE(bytes == fe.at(name)) << name;
  }
  for (const std::string& d : {a, b, c, e2, exact.out_dir}) fs::remove_all(d);
}

TEST(SimRun, EveryScenarioIsAValidRunWithTruth) {
  for (const char* name : {"corridor_loop", "calibration_floor", "chessboard", "room"}) {
    const Scenario sc = Load(name);
    const std::string dir = TempDir(name);
    const SimResult r = RunSim(sc, dir, 1, 0.5);
    const RunReader run = RunReader::Open(dir);
    EXPECT_EQ(static_cast<int>(run.depth().size()), r.depth_frames) << name;
    EXPECT_EQ(run.depth().size(), run.amplitude().size()) << name;
    EXPECT_EQ(static_cast<int>(run.rgb().size()), r.color_frames) << name;
    EXPECT_EQ(run.encoders().size(), run.groundtruth().size()) << name;
    EXPECT_GE(r.depth_frames, 10) << name;
    EXPECT_GE(r.color_frames, 5) << name;
    const DepthFrame f = run.LoadDepthFrame(3);
    int valid = 0;
    for (uint16_t v : f.depth.data) valid += v != 0;
    EXPECT_GT(valid, 64 * 48 / 2) << name << ": the camera should see something";
    EXPECT_EQ(run.LoadColor(2).image.width, 160);
    const SimTruth truth = LoadSimTruth(dir + "/truth.yaml");
    EXPECT_EQ(truth.scenario, sc.name);
    EXPECT_TRUE(truth.T_base_cam.isApprox(sc.T_base_cam, 1e-9)) << name;
    EXPECT_TRUE(truth.T_cam_rgb.isApprox(sc.T_cam_rgb, 1e-9)) << name;
    EXPECT_NEAR(truth.wheels.left_wheel_radius_m, sc.wheels.truth.left_wheel_radius_m, 1e-12);
    EXPECT_TRUE(run.config().T_base_cam.isApprox(sc.T_base_cam_nominal, 1e-9)) << name;
    EXPECT_EQ(truth.tags.size(), sc.scene.tags.size());
    if (run.landmarks()) {
      EXPECT_EQ(run.landmarks()->tags.size(), sc.scene.tags.size());
    }
    EXPECT_EQ(truth.has_chessboard, std::string(name) == "chessboard");
    fs::remove_all(dir);
  }
}

TEST(SimRun, FaultsAppearInTheRunAndTheTruth) {
  const Scenario sc = Load("room");
  Faults f;
  f.depth_gaps.push_back({0.2, 0.3});
  f.moved_landmarks.push_back({21, Eigen::Vector3d(0, 0.5, 0)});
  f.misidentified_tags.push_back({22, 40});
  const std::string dir = TempDir("faults");
  SimOptions opt;
  opt.seed = 2;
  opt.out_dir = dir;
  opt.duration_s = 1.0;
  opt.extra_faults = f;
  opt.survey_noise_m = 0.02;
  opt.write_rgb = false;
  Simulate(sc, opt);
  const RunReader run = RunReader::Open(dir);
  EXPECT_EQ(run.depth().size(), 21u - 6u);  // 0.20, 0.25, ..., 0.45 are missing
  for (const ImageEntry& e : run.depth())
    EXPECT_FALSE(e.stamp >= 0.2 - 1e-9 && e.stamp < 0.5 - 1e-9);
  const SimTruth truth = LoadSimTruth(dir + "/truth.yaml");
  ASSERT_EQ(truth.depth_gaps.size(), 1u);
  for (const TagTruth& t : truth.tags) {
    const Eigen::Vector3d moved = t.T_world_tag.translation() - t.T_world_tag_mapped.translation();
    const Landmark* lm = run.landmarks()->Find(t.id);
    ASSERT_NE(lm, nullptr);
    EXPECT_TRUE(lm->T_world_tag.isApprox(t.T_world_tag_mapped, 1e-9));
    if (t.id == 21) {
      EXPECT_NEAR(moved.y(), 0.5, 0.1);  // the moved tag (plus survey noise)
    } else {
      EXPECT_GT(moved.norm(), 1e-6);  // survey noise
      EXPECT_LT(moved.norm(), 0.15);
    }
    EXPECT_EQ(t.rendered_id, t.id == 22 ? 40 : t.id);
  }
  fs::remove_all(dir);
  opt.extra_faults = {};
  opt.extra_faults.moved_landmarks.push_back({999, Eigen::Vector3d::Zero()});
  EXPECT_THROW(Simulate(sc, opt), std::invalid_argument);
}

TEST(SimRun, BadScenarioNamesFileLineAndKey) {
  const std::string dir = TempDir("bad");
  fs::create_directories(dir);
  const std::string path = dir + "/bad.yaml";
  std::ofstream(path)
      << "name: x\nworld:\n  objects:\n    - {type: wall, from_m: [0, 0], to_m: [1, 0], "
         "material: nope}\n";
  try {
    LoadScenario(path);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "name: x\nworld: {}\ntof: {hfov_dg: 40}\npath: {waypoints_m: [[0, 0]]}\n";
  try {
    LoadScenario(path);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("tof.hfov_dg: unknown key"), std::string::npos)
        << e.what();
  }
  std::ofstream(path) << "name: x\nworld: {}\npath:\n  waypoints_m: [[0, 0], [4, 0]]\n  laps: 2\n";
  try {
    LoadScenario(path);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("path.laps: laps > 1 needs a closed path"),
              std::string::npos)
        << e.what();
  }
  // The faults block (its slip_bursts and depth_gaps readers are shared with truth.yaml): the
  // bundled scenario with its last line, `faults: {}`, replaced.
  std::ifstream bundled(std::string(TOFSLAM_DATASETS) + "/scenarios/corridor_loop.yaml");
  std::vector<std::string> lines;
  for (std::string l; std::getline(bundled, l);) lines.push_back(l);
  ASSERT_EQ(lines.back(), "faults: {}");
  lines.pop_back();
  auto with_faults = [&](const std::string& faults) {
    std::ofstream out(path);
    for (const auto& l : lines) out << l << "\n";
    out << faults;
  };
  const int faults_line = static_cast<int>(lines.size()) + 1;
  auto expect_error = [&](const std::string& faults, int line, const std::string& what) {
    with_faults(faults);
    try {
      LoadScenario(path);
      ADD_FAILURE() << "expected an InputError for " << faults;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), line);
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error(
      "faults:\n  slip_bursts:\n    - {start_s: 1, duration_s: 2, fraction: 0.5}\n    - {start_s: "
      "5, durtion_s: 1}\n",
      faults_line + 3, "faults.slip_bursts[1].durtion_s: unknown key");
  expect_error("faults:\n  depth_gaps: 3\n", faults_line + 1, "depth_gaps: expected a list");
  with_faults(
      "faults:\n  slip_bursts: [{start_s: 1, duration_s: 2}]\n  depth_gaps: [{start_s: 3, "
      "duration_s: 0.5}]\n");
  const Scenario sc = LoadScenario(path);
  ASSERT_EQ(sc.faults.slip_bursts.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.faults.slip_bursts[0].duration_s, 2.0);
  ASSERT_EQ(sc.faults.depth_gaps.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.faults.depth_gaps[0].start_s, 3.0);
  EXPECT_EQ(ResolveScenarioPath("no_such_scenario_xyz"), "");
  EXPECT_NE(ResolveScenarioPath("corridor_loop"), "");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tofslam::sim
