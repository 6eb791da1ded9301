// The bad-input catalogue (issue 18): every CLI on a table of broken inputs. Each row checks the
// exit code, that the message names what is wrong (file:line: field: what), and that --out holds
// either its earlier complete set or nothing new. Then the interruption guarantees: slam_live
// stops on SIGINT while no event arrives and writes a complete set with the rejected encoder
// lines counted; an interrupted slam_offline keeps the earlier set; a SIGKILLed --record is a
// valid run; slam_offline reruns replace stale files.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::WriteAll;

const std::string kBin = TOFSLAM_BIN_DIR;

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

Outcome RunCommand(const std::string& command) {
  const std::string log = testing::MakeTempDir("cmd") + "/log.txt";
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  Outcome o;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.output = ReadAll(log);
  return o;
}

std::set<std::string> Listing(const std::string& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.insert(e.path().filename().string());
  return names;
}

// A complete set: report.json lists files that all exist, and nothing else of tofslam's is there.
void ExpectCompleteSet(const std::string& out) {
  ASSERT_TRUE(fs::exists(out + "/report.json")) << out;
  const nlohmann::json report = nlohmann::json::parse(ReadAll(out + "/report.json"));
  ASSERT_TRUE(report.contains("output_files"));
  std::set<std::string> listed;
  for (const auto& n : report["output_files"]) {
    listed.insert(n.get<std::string>());
    EXPECT_TRUE(fs::exists(out + "/" + n.get<std::string>())) << n;
  }
  for (const std::string& name : Listing(out)) {
    EXPECT_TRUE(listed.count(name) || name.rfind("sim_run", 0) == 0) << "stray file " << name;
  }
}

struct Case {
  std::string name;
  std::function<std::string(const std::string& run, const std::string& out)> command;
  std::vector<std::string> message;  // substrings of the output, in any order
};

TEST(BadInputCatalogue, EveryToolRejectsBrokenInputClearly) {
  if (!fs::exists(kBin + "/slam_offline")) GTEST_SKIP() << "tools not built in " << kBin;
  std::vector<Case> cases = {
      {"missing run",
       [](auto, auto) { return kBin + "/run_info /nonexistent/run"; },
       {"/nonexistent/run:0:", "does not exist"}},
      {"empty depth.txt",
       [](auto run, auto) {
         WriteAll(run + "/depth.txt", "# stamp path\n");
         return kBin + "/run_info " + run;
       },
       {"depth.txt:1:", "lists no images"}},
      {"absurd focal length",
       [](auto run, auto) {
         WriteAll(run + "/run.yaml",
                  std::regex_replace(ReadAll(run + "/run.yaml"), std::regex("fx_px: 10\n"),
                                     "fx_px: 100000\n", std::regex_constants::format_first_only));
         return kBin + "/run_info " + run;
       },
       {"run.yaml:", "tof.intrinsics.fx_px", "field of view"}},
      {"tiny focal length",
       [](auto run, auto out) {
         WriteAll(run + "/run.yaml",
                  std::regex_replace(ReadAll(run + "/run.yaml"), std::regex("fx_px: 10\n"),
                                     "fx_px: 0.001\n", std::regex_constants::format_first_only));
         return kBin + "/slam_offline " + run + " --out " + out + " --no-progress";
       },
       {"field of view"}},
      {"huge images",
       [](auto run, auto) {
         WriteAll(
             run + "/run.yaml",
             std::regex_replace(ReadAll(run + "/run.yaml"), std::regex("width_px: 8\n"),
                                "width_px: 100000\n", std::regex_constants::format_first_only));
         return kBin + "/run_info " + run;
       },
       {"width_px", "at most 16384"}},
      {"no run.yaml",
       [](auto run, auto) {
         fs::remove(run + "/run.yaml");
         fs::remove(run + "/rgb.txt");
         return kBin + "/run_info " + run;
       },
       {"run.yaml:0:", "not a run directory"}},
      {"unknown tag family",
       [](auto run, auto out) {
         WriteAll(run + "/landmarks.yaml", "family: tag99zz\ntags: []\n");
         return kBin + "/slam_offline " + run + " --no-progress --out " + out;
       },
       {"landmarks.yaml:1:", "family", "unknown tag family 'tag99zz'"}},
      {"negative landmark id",
       [](auto run, auto out) {
         WriteAll(run + "/landmarks.yaml",
                  "tags:\n  - {id: -5, T_world_tag: {translation_m: [0, 0, 0], quaternion_xyzw: "
                  "[0, 0, 0, 1]}}\n");
         return kBin + "/slam_offline " + run + " --no-progress --out " + out;
       },
       {"landmarks.yaml:2:", "tags[0].id", "-5"}},
      {"map resolution 1 mm",
       [](auto run, auto out) {
         WriteAll(run + "/cfg.yaml", "mode: window\nmap:\n  resolution_m: 0.001\n");
         return kBin + "/slam_offline " + run + " --no-progress --config " + run +
                "/cfg.yaml --out " + out;
       },
       {"cfg.yaml:3:", "map.resolution_m must be in [0.01, 10]"}},
      {"duplicate config key",
       [](auto run, auto out) {
         WriteAll(run + "/cfg.yaml", "mode: window\nmode: kf\n");
         return kBin + "/slam_offline " + run + " --no-progress --config " + run +
                "/cfg.yaml --out " + out;
       },
       {"cfg.yaml:2:", "mode: duplicate key"}},
      {"unknown estimator mode",
       [](auto run, auto out) {
         WriteAll(run + "/cfg.yaml", "map:\n  resolution_m: 0.05\nmode: ukf\n");
         return kBin + "/slam_offline " + run + " --no-progress --config " + run +
                "/cfg.yaml --out " + out;
       },
       {"cfg.yaml:3:", "mode", "expected one of window, kf, odometry, icp, got 'ukf'"}},
      {"unknown robust loss",
       [](auto run, auto out) {
         WriteAll(run + "/cfg.yaml", "window:\n  icp_loss:\n    type: tukey\n");
         return kBin + "/slam_offline " + run + " --no-progress --config " + run +
                "/cfg.yaml --out " + out;
       },
       {"cfg.yaml:3:", "window.icp_loss.type", "expected one of none, huber, cauchy"}},
      {"zero information",
       [](auto run, auto out) {
         WriteAll(run + "/g.g2o",
                  "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 0 0 0 0 0 0 0\n");
         return kBin + "/pose_graph_optimize " + run + "/g.g2o " + out + "/g_out.g2o";
       },
       {"g.g2o:2:", "not positive definite"}},
      {"self-loop edge",
       [](auto run, auto out) {
         WriteAll(run + "/g.g2o",
                  "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nEDGE_SE3:QUAT 0 0 1 0 0 0 0 0 1 1 0 0 0 0 0 1 "
                  "0 0 0 0 1 0 0 0 1 0 0 1 0 1\n");
         return kBin + "/pose_graph_optimize " + run + "/g.g2o " + out + "/g_out.g2o";
       },
       {"g.g2o:2:", "connects a vertex to itself"}},
      {"degenerate Sim(3)",
       [](auto run, auto) {
         WriteAll(run + "/est.tum",
                  "0.0 1 1 1 0 0 0 1\n0.1 1 1 1 0 0 0 1\n0.2 1 1 1 0 0 0 1\n0.3 1 1 1 0 0 0 1\n");
         return kBin + "/trajectory_eval " + run + "/groundtruth.txt " + run + "/est.tum --sim3";
       },
       {"4 pairs associated", "Sim(3) alignment is degenerate"}},
      {"negative duration",
       [](auto, auto out) {
         return kBin + "/tofslam_simulate --scenario corridor_loop --seed 1 --duration -5 --out " +
                out + "/sim";
       },
       {"--duration"}},
      {"negative rate",
       [](auto run, auto out) {
         return kBin + "/slam_live --source replay:" + run + " --rate -1 --out " + out;
       },
       {"--rate"}},
      {"7-Scenes without intrinsics",
       [](auto run, auto out) {
         const std::string src = run + "/7s";
         fs::create_directories(src);
         fs::copy_file(run + "/depth/" + Listing(run + "/depth").begin()->c_str(),
                       src + "/frame-000000.depth.png");
         return kBin + "/run_import --format 7scenes " + src + " " + out + "/imported";
       },
       {"camera-intrinsics.txt:0:", "missing"}},
      {"corrupt depth PNG",
       [](auto run, auto out) {
         WriteAll(run + "/depth/" + *Listing(run + "/depth").begin(), "not a png at all");
         return kBin + "/slam_offline " + run + " --no-progress --out " + out;
       },
       {"depth.txt:2:", "not a PNG or JPEG file"}},
      {"odometry stamps going back",
       [](auto run, auto) {
         WriteAll(run + "/odometry.txt", "0.00 0 0\n0.02 10 10\n0.01 20 20\n");
         return kBin + "/run_info " + run;
       },
       {"odometry.txt:3:", "does not increase"}},
      {"run.yaml syntax error",
       [](auto run, auto) {
         WriteAll(run + "/run.yaml", "name: x\ntof:\n  intrinsics: [1, 2\n");
         return kBin + "/run_info " + run;
       },
       {"run.yaml:", "invalid YAML"}},
      {"run.yaml list where a number belongs",
       [](auto run, auto) {
         WriteAll(run + "/run.yaml",
                  std::regex_replace(ReadAll(run + "/run.yaml"), std::regex("fx_px: 10\n"),
                                     "fx_px: [10, 1]\n", std::regex_constants::format_first_only));
         return kBin + "/run_info " + run;
       },
       {"run.yaml:", "tof.intrinsics.fx_px: expected a number"}},
      {"run.yaml is a directory",
       [](auto run, auto) {
         fs::remove(run + "/run.yaml");
         fs::create_directories(run + "/run.yaml");
         return kBin + "/run_info " + run;
       },
       {"run.yaml:0:", "is a directory"}},
      {"NaN in a trajectory",
       [](auto run, auto) {
         WriteAll(run + "/est.tum", "0.0 0 0 0 0 0 0 1\n0.1 nan 0 0 0 0 0 1\n");
         return kBin + "/trajectory_eval " + run + "/groundtruth.txt " + run + "/est.tum";
       },
       {"est.tum:2:", "tx", "is not finite"}},
      {"corrupt .ot map",
       [](auto run, auto) {
         WriteAll(run + "/map.ot", "# Octomap OcTree file\nid ColorOcTree\nsize 99999999\n");
         return kBin + "/map_view " + run + "/map.ot --serve 127.0.0.1:0";
       },
       {"map.ot", "not a ColorOcTree .ot file"}},
      {"icp_odometry without a run",
       [](auto, auto out) {
         return kBin + "/icp_odometry /nonexistent/run --out " + out + "/icp.tum";
       },
       {"/nonexistent/run:0:", "does not exist"}},
      {"colour-ToF calibration without a board",
       [](auto run, auto out) {
         return kBin + "/calibrate_rgb_tof " + run + " --out " + out + "/calib.yaml";
       },
       {"found in 0 colour and 0 ToF images", "check the board size"}},
      {"robot-camera calibration without a floor",
       [](auto run, auto out) {
         return kBin + "/calibrate_robot_camera " + run + " --out " + out + "/calib.yaml";
       },
       {"no floor plane found"}},
      {"benchmark suite syntax error",
       [](auto run, auto out) {
         WriteAll(run + "/suite.yaml", "runs: [\n");
         return kBin + "/slam_benchmark --suite " + run + "/suite.yaml --out " + out;
       },
       {"suite.yaml:", "invalid YAML"}},
      {"unknown scenario",
       [](auto, auto out) {
         return kBin + "/tofslam_simulate --scenario nowhere --out " + out + "/sim";
       },
       {"scenario 'nowhere'", "neither a file nor a bundled scenario"}},
      {"MR.CLAM time going back",
       [](auto run, auto) {
         const std::string d = run + "/mrclam";
         fs::create_directories(d);
         WriteAll(d + "/Barcodes.dat", "6 63\n");
         WriteAll(d + "/Landmark_Groundtruth.dat", "6 1.0 2.0 0 0\n");
         WriteAll(d + "/Robot1_Odometry.dat", "10.0 0.1 0\n10.1 0.1 0\n9.0 0.1 0\n");
         WriteAll(d + "/Robot1_Groundtruth.dat", "10.0 0 0 0\n10.2 0.02 0 0\n");
         WriteAll(d + "/Robot1_Measurement.dat", "10.05 63 2.0 0.1\n");
         return kBin + "/mrclam_benchmark " + d + " --robot 1";
       },
       {"Robot1_Odometry.dat:3:", "goes back"}},
      {"g2o zero quaternion",
       [](auto run, auto out) {
         WriteAll(run + "/g.g2o", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 0\n");
         return kBin + "/pose_graph_optimize " + run + "/g.g2o " + out + "/g_out.g2o";
       },
       {"g.g2o:1:", "quaternion"}},
      {"g2o negative-definite information",
       [](auto run, auto out) {
         WriteAll(run + "/g.g2o", "EDGE_SE2 0 1 1 0 0 -1 0 0 -1 0 -1\n");
         return kBin + "/pose_graph_optimize " + run + "/g.g2o " + out + "/g_out.g2o";
       },
       {"g.g2o:1:", "not positive definite"}},
      {"g2o disconnected vertex",
       [](auto run, auto out) {
         WriteAll(run + "/g.g2o",
                  "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 7 5 0 0\n"
                  "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n");
         return kBin + "/pose_graph_optimize " + run + "/g.g2o " + out + "/g_out.g2o";
       },
       {"g.g2o:", "vertex 7 is connected to vertex 0 by no chain"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string run = testing::WriteTinyRun("catalogue");
    const std::string out = testing::MakeTempDir("catalogue-out");
    WriteAll(out + "/report.json", "{\"earlier\": true}\n");  // an earlier set must stay as it was
    const std::set<std::string> before = Listing(out);
    const Outcome o = RunCommand(c.command(run, out));
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_LT(o.exit_code, 128) << "killed by a signal: " << o.output;
    for (const std::string& m : c.message)
      EXPECT_NE(o.output.find(m), std::string::npos) << m << " in:\n" << o.output;
    EXPECT_EQ(Listing(out), before) << "half output in " << out;
    EXPECT_EQ(ReadAll(out + "/report.json"), "{\"earlier\": true}\n");
  }
}

// All-or-nothing sets: a --no-map rerun removes the earlier maps; an output path that is a
// directory fails with its name (not "Success").
TEST(BadInputCatalogue, OutputSetsAreCompleteAndStaleFilesGo) {
  if (!fs::exists(kBin + "/slam_offline")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string run = testing::WriteTinyRun("sets");
  const std::string out = testing::MakeTempDir("sets-out");
  const std::string cmd = kBin + "/slam_offline " + run + " --no-progress --out " + out;
  ASSERT_EQ(RunCommand(cmd).exit_code, 0);
  ExpectCompleteSet(out);
  EXPECT_TRUE(fs::exists(out + "/map.bt"));
  ASSERT_EQ(RunCommand(cmd + " --no-map").exit_code, 0);
  ExpectCompleteSet(out);
  EXPECT_FALSE(fs::exists(out + "/map.bt"));
  EXPECT_FALSE(fs::exists(out + "/map_top.png"));
  // An orphan staging folder of a killed process is removed by the next run.
  fs::create_directories(out + "/.tofslam-staging-999999999");
  fs::create_directories(out + "/trajectory.tum.d");
  fs::remove(out + "/keyframes.tum");
  fs::create_directories(out + "/keyframes.tum");
  const Outcome o = RunCommand(cmd + " --no-map");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.output.find("keyframes.tum: is a directory"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("Success"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out + "/.tofslam-staging-999999999"));
}

// slam_live with an idle UDP source stops within a second of SIGINT; a far-future stamp is
// rejected, counted in live_stats.json and report.json, and later valid lines are accepted.
TEST(BadInputCatalogue, SlamLiveStopsWhileIdleAndCountsRejectedLines) {
  if (!fs::exists(kBin + "/slam_live")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string run = testing::WriteTinyRun("live");
  const std::string out = testing::MakeTempDir("live-out");
  const int port = 20000 + ::getpid() % 20000;
  const std::string udp = " > /dev/udp/127.0.0.1/" + std::to_string(port);
  const std::string script =
      "bash -c '" + kBin + "/slam_live --no-status --source udp:127.0.0.1:" + std::to_string(port) +
      " --calibration " + run + "/run.yaml --out " + out + " & p=$!; sleep 4; " +
      "printf \"10.00 0 0\\n\"" + udp + "; sleep 0.05; printf \"1000010 10000 10000\\n\"" + udp +
      "; sleep 0.05; printf \"10.10 5 5\\n\"" + udp + "; sleep 0.05; printf \"10.20 10 10\\n\"" +
      udp + "; sleep 1; t0=$(date +%s%N); kill -INT $p; wait $p; rc=$?; " +
      "echo \"rc=$rc ms=$(( ($(date +%s%N) - t0) / 1000000 ))\"'";
  const Outcome o = RunCommand(script);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("rc=(\\d+) ms=(\\d+)"))) << o.output;
  EXPECT_EQ(m[1], "0") << o.output;
  // About 0.1 s on an idle machine (stop, drain, write the set); the bound leaves room for a
  // loaded CI machine (before the fix it never stopped at all).
  EXPECT_LT(std::stoi(m[2]), 5000) << "SIGINT took " << m[2] << " ms";
  ExpectCompleteSet(out);
  const nlohmann::json stats = nlohmann::json::parse(ReadAll(out + "/live_stats.json"));
  EXPECT_EQ(stats["encoder_line_rejections"], 1) << stats.dump(2);
  EXPECT_EQ(stats["encoder_ticks"]["accepted"], 3) << stats.dump(2);
  const nlohmann::json report = nlohmann::json::parse(ReadAll(out + "/report.json"));
  EXPECT_EQ(report["encoder_line_rejections"], 1);
}

// SIGINT stops slam_offline mid-run: exit 130, the earlier set untouched, no staging left.
TEST(BadInputCatalogue, InterruptedSlamOfflineKeepsTheEarlierSet) {
  if (!fs::exists(kBin + "/slam_offline")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string dir = testing::MakeTempDir("offline-int");
  const std::string run = dir + "/run", out = dir + "/out", log = dir + "/log.txt";
  ASSERT_EQ(RunCommand(kBin +
                       "/tofslam_simulate --scenario corridor_loop --seed 2 --duration 10 "
                       "--out " +
                       run)
                .exit_code,
            0);
  fs::create_directories(out);
  WriteAll(out + "/report.json", "{\"earlier\": true}\n");
  // Interrupted once its progress line shows (the run takes about 0.5 s in Release).
  const Outcome o =
      RunCommand("bash -c '" + kBin + "/slam_offline " + run + " --out " + out + " > " + log +
                 " 2>&1 & p=$!; for i in $(seq 1000); do grep -q % " + log +
                 " && break; sleep 0.01; done; kill -INT $p; wait $p; echo rc=$?'");
  const std::string text = ReadAll(log);
  EXPECT_NE(o.output.find("rc=130"), std::string::npos) << o.output << text;
  EXPECT_NE(text.find("interrupted: no outputs written"), std::string::npos) << text;
  EXPECT_EQ(Listing(out), std::set<std::string>{"report.json"});
  EXPECT_EQ(ReadAll(out + "/report.json"), "{\"earlier\": true}\n");
}

// SIGINT / SIGTERM in the other tools: the process ends at once, an earlier run in --out stays
// whole, and neither temporary files nor the partial folder remain once the next run starts.
TEST(BadInputCatalogue, InterruptedSimulatorLeavesTheEarlierRunWhole) {
  if (!fs::exists(kBin + "/tofslam_simulate")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string dir = testing::MakeTempDir("sim-int");
  const std::string run = dir + "/run";
  const std::string sim = kBin + "/tofslam_simulate --scenario corridor_loop --seed 3 --out " + run;
  ASSERT_EQ(RunCommand(sim + " --duration 2").exit_code, 0);
  const std::string earlier = ReadAll(run + "/depth.txt");
  const std::string log = testing::MakeTempDir("sim-int-log") + "/stderr.txt";
  for (const char* sig : {"INT", "TERM"}) {
    SCOPED_TRACE(sig);
    // Interrupted while it renders (a 60 s run takes about 10 s), once its progress line shows:
    // before it has installed its handlers, a background job of a non-interactive shell ignores
    // SIGINT, and on a loaded machine that can take longer than a fixed delay.
    const Outcome o =
        RunCommand("bash -c '" + sim + " --duration 60 2> " + log +
                   " & p=$!; for i in $(seq 3000); do grep -q % " + log +
                   " && break; sleep 0.01; done; kill -" + sig + " $p; wait $p; echo rc=$?'");
    EXPECT_NE(o.output.find(std::string("rc=") + (sig[0] == 'I' ? "130" : "143")),
              std::string::npos)
        << o.output;
    EXPECT_EQ(ReadAll(run + "/depth.txt"), earlier);
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    }
  }
  ASSERT_EQ(RunCommand(sim + " --duration 1").exit_code, 0);  // removes the killed one's folder
  EXPECT_EQ(Listing(dir), std::set<std::string>{"run"});
  EXPECT_NE(ReadAll(run + "/depth.txt"), earlier);
}

// SIGTERM to slam_benchmark while a cell runs: the cell's process gets it too (no orphan
// simulator writing on), and no partial run is left in place of the cached one.
TEST(BadInputCatalogue, InterruptedBenchmarkStopsItsChild) {
  if (!fs::exists(kBin + "/slam_benchmark")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string dir = testing::MakeTempDir("bench-int");
  fs::create_directories(dir + "/datasets");
  WriteAll(dir + "/datasets/suite.yaml",
           "runs:\n  - {name: long, scenario: corridor_loop, seed: 5, args: [--duration, '60'], "
           "modes: [odometry]}\n");
  const std::string child = "\"[t]ofslam_simulate.*" + dir + "\"";  // [t]: not this shell
  const Outcome o = RunCommand(
      "bash -c '" + kBin + "/slam_benchmark --suite " + dir + "/datasets/suite.yaml --runs-dir " +
      dir + "/runs --out " + dir + "/out & p=$!; for i in $(seq 400); do pgrep -f " + child +
      " > /dev/null && break; sleep 0.05; done; pgrep -f " + child +
      " > /dev/null && echo child-started; kill -TERM $p; wait $p; echo rc=$?; sleep 1; pgrep -f " +
      child + " > /dev/null && echo child-alive || echo child-gone'");
  EXPECT_NE(o.output.find("child-started"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("rc=143"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("child-gone"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir + "/runs/long")) << "a run appeared although it was interrupted";
}

// A SIGKILLed recording is a valid run up to its last flushed frame.
TEST(BadInputCatalogue, KilledRecordingIsAValidRun) {
  if (!fs::exists(kBin + "/slam_live")) GTEST_SKIP() << "tools not built in " << kBin;
  const std::string run = testing::WriteTinyRun("rec");
  const std::string out = testing::MakeTempDir("rec-out");
  const std::string rec = out + "/recording";
  const Outcome o = RunCommand(
      "bash -c '" + kBin + "/slam_live --no-status --rate 0.5 --source replay:" + run + " --out " +
      out + "/live --record " + rec + " & p=$!; for i in $(seq 200); do [ -f " + rec +
      "/depth.txt ] && break; sleep 0.05; done; sleep 0.2; kill -KILL $p; wait $p; true'");
  ASSERT_TRUE(fs::exists(rec + "/run.yaml")) << o.output;
  const Outcome info = RunCommand(kBin + "/run_info " + rec);
  EXPECT_EQ(info.exit_code, 0) << info.output;
}

}  // namespace
}  // namespace tofslam
