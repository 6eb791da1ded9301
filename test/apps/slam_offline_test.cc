// End to end: a short simulated run through slam_offline's RunOffline: trajectory near the
// ground truth, map files that OctoMap's own readers load, occupied walls and a free interior,
// a 2D grid whose occupied cells lie on the scenario's walls, a parsable PLY, a complete report --
// and bad input that ends with a clear error and no output.
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "apps/pipeline/offline_runner.h"
#include "map/occupancy_grid_io.h"
#include "sensors/input_error.h"
#include "sensors/io/import_7scenes.h"
#include "sensors/io/tum_io.h"
#include "sensors/sim/simulator.h"
#include "test/apps/simulated_corridor.h"
#include "test/sensors/test_run_fixture.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& tag) { return testing::MakeTempDir("e2e-" + tag); }

const std::string& CorridorRun() { return testing::SimulatedCorridor(3, 12.0); }

// A true viewing ray of the camera that hits the inner wall within 3 m: a point just behind the
// wall's surface and the point half way (the simulator's own ray caster gives the wall).
struct WallRay {
  Eigen::Vector3d wall, mid;
};

std::vector<WallRay> WallRays(const sim::Scene& scene, const Eigen::Isometry3d& T_base_cam,
                              const std::vector<StampedPose>& gt) {
  std::vector<WallRay> rays;
  for (size_t i = 100; i < gt.size(); i += 100) {
    const Eigen::Isometry3d T_world_cam = gt[i].pose * T_base_cam;
    const Eigen::Vector3d origin = T_world_cam.translation();
    const Eigen::Vector3d dir = T_world_cam.linear().col(2).normalized();
    const sim::RayHit hit = sim::Raycast(scene.quads, origin, dir);
    if (!hit.hit || hit.range_m > 3.0) continue;
    rays.push_back({origin + dir * (hit.range_m + 0.02), origin + dir * (0.5 * hit.range_m)});
  }
  return rays;
}

// Distance in the floor plane from p to the nearest wall (a vertical quad) of the scene.
double DistanceToWall(const sim::Scene& scene, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const sim::Quad& q : scene.quads) {
    const bool u_vertical = std::abs(q.edge_u.z()) > 0.9 * q.edge_u.norm();
    const bool v_vertical = std::abs(q.edge_v.z()) > 0.9 * q.edge_v.norm();
    if (u_vertical == v_vertical) continue;  // floors, ceilings
    const Eigen::Vector2d a = q.origin.head<2>();
    const Eigen::Vector2d ab = (u_vertical ? q.edge_v : q.edge_u).head<2>();
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

TEST(SlamOffline, ShortCorridorRunGivesTrajectoryMapAndReport) {
  const std::string out = TempDir("out");
  pipeline::OfflineOptions o;
  o.run_dir = CorridorRun();
  o.out_dir = out;
  o.mode = "window";
  o.progress = false;
  const pipeline::OfflineResult r = pipeline::RunOffline(o);

  // Trajectory: one pose per depth frame, close to the ground truth.
  const std::vector<StampedPose> traj = ReadTumFile(out + "/trajectory.tum");
  EXPECT_EQ(traj.size(), r.report["frames"].get<size_t>());
  EXPECT_GT(traj.size(), 200u);
  ASSERT_TRUE(r.report["ate_rmse_m"].is_number());
  EXPECT_LT(r.report["ate_rmse_m"].get<double>(), 0.10);
  // Every stage is timed, writing the outputs included.
  for (const char* stage : {"cloud", "icp", "load_depth", "map_insert", "write_trajectories",
                            "write_map_files", "write_map_pngs", "write_grid"}) {
    EXPECT_TRUE(r.report["stages"].contains(stage)) << stage;
  }
  for (const char* key : {"ate_rmse_m", "realtime_factor", "peak_rss_mb", "keyframes", "frames",
                          "stages", "factors", "rejections", "map", "measurements_digest"}) {
    EXPECT_TRUE(r.report.contains(key)) << key;
  }
  // The real-time factor with the outputs' writing counted too, in report.json as well.
  EXPECT_GT(r.report["wall_s_with_outputs"].get<double>(), r.report["wall_s"].get<double>());
  EXPECT_LT(r.report["realtime_factor_with_outputs"].get<double>(),
            r.report["realtime_factor"].get<double>());
  EXPECT_GT(r.report["realtime_factor_with_outputs"].get<double>(), 0.0);
  std::ifstream rep(out + "/report.json");
  EXPECT_FALSE(nlohmann::json::parse(rep, nullptr, false).is_discarded());

  // .bt loads in OctoMap's OcTree reader, .ot as a ColorOcTree.
  octomap::OcTree bt(0.1);
  ASSERT_TRUE(bt.readBinary(out + "/map.bt"));
  EXPECT_GT(bt.size(), 1000u);
  std::unique_ptr<octomap::AbstractOcTree> ot(octomap::AbstractOcTree::read(out + "/map.ot"));
  ASSERT_TRUE(ot);
  auto* color_tree = dynamic_cast<octomap::ColorOcTree*>(ot.get());
  ASSERT_NE(color_tree, nullptr);

  // The camera looks at the inner wall: along each true viewing ray the voxel at the wall is
  // occupied and the voxel half way is free.
  sim::Scenario sc = sim::LoadScenario(sim::ResolveScenarioPath("corridor_loop"));
  const sim::Scene scene = sim::PrepareScene(sc, sc.faults, 3, 0.0, 0.0);
  const std::vector<StampedPose> gt = ReadTumFile(CorridorRun() + "/groundtruth.txt");
  const std::vector<WallRay> rays = WallRays(scene, sc.T_base_cam, gt);
  int occupied = 0, free = 0;
  const int tested = static_cast<int>(rays.size());
  for (const WallRay& r : rays) {
    const octomap::OcTreeNode* nw = bt.search(r.wall.x(), r.wall.y(), r.wall.z());
    const octomap::OcTreeNode* nm = bt.search(r.mid.x(), r.mid.y(), r.mid.z());
    if (nw && bt.isNodeOccupied(nw)) ++occupied;
    if (nm && !bt.isNodeOccupied(nm)) ++free;
  }
  ASSERT_GE(tested, 5);
  EXPECT_GE(occupied, tested * 8 / 10) << occupied << "/" << tested;
  EXPECT_GE(free, tested * 9 / 10) << free << "/" << tested;

  // The 2D grid (map_grid.yaml + .pgm, read back as map_server reads them) against the
  // scenario's walls: occupied cells lie on a wall, free cells do not, and along the same rays
  // the cell at the wall is occupied and the one half way is free.
  const map::OccupancyGrid grid = map::ReadMapServerGrid(out + "/map_grid.yaml");
  std::ifstream written_report(out + "/report.json");
  const nlohmann::json written = nlohmann::json::parse(written_report, nullptr, false);
  ASSERT_TRUE(written.contains("grid"));
  EXPECT_EQ(written["grid"]["occupied_cells"].get<size_t>(),
            grid.Count(map::OccupancyGrid::kOccupied));
  size_t on_wall = 0, free_on_wall = 0;
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      const double d = DistanceToWall(scene, grid.CellCenter(x, y));
      if (grid.At(x, y) == map::OccupancyGrid::kOccupied && d < 0.1) ++on_wall;
      if (grid.At(x, y) == map::OccupancyGrid::kFree && d < 0.02) ++free_on_wall;
    }
  }
  const size_t grid_occupied = grid.Count(map::OccupancyGrid::kOccupied);
  const size_t grid_free = grid.Count(map::OccupancyGrid::kFree);
  EXPECT_GT(grid_occupied, 100u);
  EXPECT_GE(on_wall, grid_occupied * 95 / 100) << on_wall << "/" << grid_occupied;
  EXPECT_GT(grid_free, grid_occupied);
  EXPECT_LE(free_on_wall, grid_free / 100) << free_on_wall << "/" << grid_free;
  int grid_hits = 0, grid_free_mid = 0;
  for (const WallRay& r : rays) {
    grid_hits += grid.AtWorld(r.wall.head<2>()) == map::OccupancyGrid::kOccupied;
    grid_free_mid += grid.AtWorld(r.mid.head<2>()) == map::OccupancyGrid::kFree;
  }
  EXPECT_GE(grid_hits, tested * 8 / 10) << grid_hits << "/" << tested;
  EXPECT_GE(grid_free_mid, tested * 9 / 10) << grid_free_mid << "/" << tested;

  // PLY: header vertex count matches the payload (binary little endian, 15 bytes per vertex).
  std::ifstream ply(out + "/map.ply", std::ios::binary);
  std::string line;
  size_t vertices = 0, header_bytes = 0;
  while (std::getline(ply, line)) {
    header_bytes += line.size() + 1;
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
    if (line == "end_header") break;
  }
  EXPECT_EQ(vertices, r.report["map"]["occupied_voxels"].get<size_t>());
  // Loop closing keeps every keyframe's map cloud for the map built at the end, compact: at most
  // 20 kB for a 64x48 keyframe (200 MB for 10 000; a PointCloud takes about 54 kB).
  const auto stored = r.report["map"]["stored_keyframe_clouds"].get<size_t>();
  EXPECT_EQ(stored, r.report["keyframes"].get<size_t>());
  EXPECT_LE(r.report["map"]["stored_keyframe_clouds_mb"].get<double>() * 1e6, 20e3 * stored);
  EXPECT_EQ(fs::file_size(out + "/map.ply"), header_bytes + vertices * 15);
  for (const char* f :
       {"keyframes.tum", "map_top.png", "map_side.png", "map_grid.pgm", "map_grid.png"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

size_t FileCount(const std::string& dir) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++n;
  return n;
}

TEST(SlamOffline, ImageCorruptHalfwayGivesErrorAndNoOutput) {
  const std::string run = TempDir("bad") + "/run";
  fs::copy(CorridorRun(), run, fs::copy_options::recursive);
  // Corrupt a depth image in the middle of the run.
  std::vector<fs::path> pngs;
  for (const auto& e : fs::directory_iterator(run + "/depth")) pngs.push_back(e.path());
  std::sort(pngs.begin(), pngs.end());
  const fs::path victim = pngs[pngs.size() / 2];
  std::ofstream(victim, std::ios::binary | std::ios::trunc) << "\x89PNG\r\n\x1a\n garbage";
  for (int threads : {1, 2}) {  // the depth prefetch thread hands over the same error
    SCOPED_TRACE(threads);
    const std::string out = TempDir("badout" + std::to_string(threads));
    pipeline::OfflineOptions o;
    o.run_dir = run;
    o.out_dir = out;
    o.progress = false;
    o.threads = threads;
    try {
      pipeline::RunOffline(o);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("depth.txt:"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(victim.filename().string()), std::string::npos);
    }
    EXPECT_EQ(FileCount(out), 0u);
  }
}

// Two threads: depth decoding and clouds on prefetch workers, keyframe completion and the backend
// on threads of their own, the pictures beside the map files. An injected closure makes the
// global graph solve during the run, on the backend thread. The measurements and the closures'
// decisions are identical; the solvers' sums are not bit-reproducible across threads (their
// order follows where blocks were allocated; seen before the keyframe threads too), so poses
// and switch weights are compared to 1e-5 (an ASan build gave poses 1.3e-6 m apart).
TEST(SlamOffline, TwoThreadsGiveTheSameResultsAsOne) {
  std::map<int, std::string> digest, closures;
  std::map<int, std::vector<StampedPose>> trajectory, keyframes;
  std::map<int, std::vector<double>> switches;
  for (int threads : {1, 2}) {
    pipeline::OfflineOptions o;
    o.run_dir = CorridorRun();
    o.out_dir = TempDir("threads" + std::to_string(threads));
    o.progress = false;
    o.threads = threads;
    // The window's solves stop at a time budget (0.05 s), which a loaded machine can reach on
    // one run and not the other; this test is about the threads, so the budget is out of reach.
    o.overrides = {"loop_closure.inject_false_loop_at_keyframe=20",
                   "loop_closure.inject_false_loop_gap=10", "window.max_solve_time_s=10"};
    const pipeline::OfflineResult r = pipeline::RunOffline(o);
    EXPECT_GE(r.report["loop_closure"]["global_solves"].get<int>(), 2);
    trajectory[threads] = ReadTumFile(o.out_dir + "/trajectory.tum");
    keyframes[threads] = ReadTumFile(o.out_dir + "/keyframes.tum");
    EXPECT_GT(fs::file_size(o.out_dir + "/map.ot"), 1000u);
    EXPECT_GT(fs::file_size(o.out_dir + "/map_top.png"), 1000u);
    digest[threads] = r.report["measurements_digest"].get<std::string>();
    for (const auto& c : r.report["loop_closure"]["closures"]) {
      closures[threads] += c["reason"].get<std::string>() + " " + c["keyframe"].dump() + "-" +
                           c["candidate"].dump() + " " + c["accepted"].dump() + "; ";
      if (c.contains("switch")) switches[threads].push_back(c["switch"].get<double>());
    }
    // Both threads' stages are timed: the worker's decoding and clouds, the pipeline's wait.
    EXPECT_GT(r.report["stages"]["cloud"]["count"].get<int>(), 100);
    EXPECT_GT(r.report["stages"]["load_depth"]["count"].get<int>(), 100);
    EXPECT_EQ(r.report["stages"].contains("wait_depth"), threads == 2);
  }
  EXPECT_EQ(digest[1], digest[2]);
  EXPECT_FALSE(closures[1].empty());
  EXPECT_EQ(closures[1], closures[2]);
  ASSERT_EQ(switches[1].size(), switches[2].size());
  for (size_t i = 0; i < switches[1].size(); ++i) EXPECT_NEAR(switches[1][i], switches[2][i], 1e-5);
  EXPECT_GT(trajectory[1].size(), 100u);
  for (auto* poses : {&trajectory, &keyframes}) {
    const std::vector<StampedPose>&a = (*poses)[1], &b = (*poses)[2];
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].stamp, b[i].stamp);
      EXPECT_LT((a[i].pose.translation() - b[i].pose.translation()).norm(), 1e-5) << i;
      EXPECT_LT(Eigen::AngleAxisd(a[i].pose.linear().transpose() * b[i].pose.linear()).angle(),
                1e-5)
          << i;
    }
  }
}

// A keyframe whose tag detection was worthwhile for the ToF camera's view only: the colour
// image is not searched (tag_search.skip_colour_without_tags, default), and nothing is lost --
// the same measurements as with the whole colour image searched.
TEST(SlamOffline, ColourImageWithoutPredictedTagsIsNotSearched) {
  std::map<bool, nlohmann::json> report;
  for (bool skip : {true, false}) {
    pipeline::OfflineOptions o;
    o.run_dir = CorridorRun();
    o.out_dir = TempDir(skip ? "colour-skip" : "colour-whole");
    o.progress = false;
    o.build_map = false;
    o.overrides = {std::string("tag_search.skip_colour_without_tags=") + (skip ? "true" : "false")};
    report[skip] = pipeline::RunOffline(o).report;
  }
  const nlohmann::json &on = report[true]["landmarks"], &off = report[false]["landmarks"];
  EXPECT_GE(on["rgb_without_predicted_tag"].get<int>(), 1);
  EXPECT_EQ(off["rgb_without_predicted_tag"].get<int>(), 0);
  EXPECT_EQ(on["rgb_images"].get<int>() + on["rgb_without_predicted_tag"].get<int>(),
            off["rgb_images"].get<int>());
  EXPECT_GE(on["accepted"].get<int>(), 1);
  EXPECT_EQ(on["accepted"], off["accepted"]);
  EXPECT_EQ(report[true]["measurements_digest"], report[false]["measurements_digest"]);
}

// --final-batch in window mode is the global keyframe graph solved to convergence (closures and
// odometry faults included); without loop closing it is the separate keyframe batch.
TEST(SlamOffline, FinalBatchIsTheGlobalGraphWhenLoopsAreClosed) {
  std::map<bool, double> ate;
  for (bool loops : {true, false}) {
    pipeline::OfflineOptions o;
    o.run_dir = CorridorRun();
    o.out_dir = TempDir(loops ? "batch-graph" : "batch-plain");
    o.progress = false;
    o.write_pngs = false;
    o.build_map = false;
    o.final_batch = true;
    if (!loops) o.overrides = {"loop_closure.enabled=false"};
    const pipeline::OfflineResult r = pipeline::RunOffline(o);
    EXPECT_TRUE(r.report["final_batch"].get<bool>());
    EXPECT_EQ(r.report["batch"]["by"], loops ? "global_graph" : "keyframe_graph_batch");
    EXPECT_GT(r.report["batch"]["factors"]["odometry"].get<int>(), 10);
    ate[loops] = r.report["ate_rmse_m"].get<double>();
    EXPECT_LT(ate[loops], 0.10);
  }
  // The same factors but for the graph's wheel calibration: close results.
  EXPECT_NEAR(ate[true], ate[false], 0.02);
}

// The global graph solved on its own thread (slam_live's way): the keyframes and closures that
// arrive during a solve wait for it and the window takes the correction late, so the result is
// close to the inline solve's, not identical. A closure (the benchmark's false one, which the
// switchable constraint neutralises) makes the run solve during the run and at the end.
TEST(SlamOffline, BackgroundGraphSolveGivesTheInlineResult) {
  std::map<bool, nlohmann::json> report;
  for (bool background : {false, true}) {
    pipeline::OfflineOptions o;
    o.run_dir = CorridorRun();
    o.out_dir = TempDir(background ? "solve-background" : "solve-inline");
    o.progress = false;
    o.write_pngs = false;
    o.build_map = false;
    o.overrides = {
        "loop_closure.inject_false_loop_at_keyframe=20", "loop_closure.inject_false_loop_gap=10",
        std::string("loop_closure.solve_in_background=") + (background ? "true" : "false")};
    report[background] = pipeline::RunOffline(o).report;
    const nlohmann::json& r = report[background];
    EXPECT_EQ(r["config"]["loop_closure"]["solve_in_background"].get<bool>(), background);
    EXPECT_GE(r["loop_closure"]["global_solves"].get<int>(), 2) << background;
    // The injected closure entered the graph (in the background: after the solve it waited for).
    int injected_in_graph = 0;
    for (const auto& c : r["loop_closure"]["closures"])
      injected_in_graph += c["reason"] == "injected" && c.contains("switch");
    EXPECT_EQ(injected_in_graph, 1) << background;
    EXPECT_EQ(r["loop_closure"]["neutralised_by_switch"],
              report[false]["loop_closure"]["neutralised_by_switch"]);
  }
  EXPECT_NEAR(report[true]["ate_rmse_m"].get<double>(), report[false]["ate_rmse_m"].get<double>(),
              0.01);
  EXPECT_LT(report[true]["ate_rmse_m"].get<double>(), 0.05);
}

// A kidnap without tags (the room driven twice, tags off; in the second lap the robot is carried
// 1 m with its sensors off): the geometric search must not reach across the break, and the
// appearance index re-anchors the estimate at a first-lap keyframe. Without it, the second lap
// stays 1 m off.
TEST(SlamOffline, AppearanceReanchorsAfterAKidnapWithoutTags) {
  const std::string run = TempDir("room-kidnap") + "/run";
  sim::SimOptions so;
  so.seed = 1;
  so.out_dir = run;
  so.laps = 2;
  so.extra_faults.kidnaps.push_back({24.0, 2.0, 1.0});
  sim::Simulate(sim::LoadScenario(sim::ResolveScenarioPath("room")), so);
  std::map<bool, nlohmann::json> report;
  for (bool appearance : {true, false}) {
    pipeline::OfflineOptions o;
    o.run_dir = run;
    o.out_dir = TempDir(appearance ? "kidnap-appearance" : "kidnap-geometry");
    o.progress = false;
    o.write_pngs = false;
    o.build_map = false;
    o.overrides = {"use_landmarks=false", std::string("loop_closure.appearance.enabled=") +
                                              (appearance ? "true" : "false")};
    report[appearance] = pipeline::RunOffline(o).report;
    const nlohmann::json& lc = report[appearance]["loop_closure"];
    EXPECT_EQ(lc["measurement_breaks"].get<int>(), 1) << appearance;
    EXPECT_EQ(lc["false_accepted"].get<int>(), 0) << appearance;
  }
  const nlohmann::json& with = report[true]["loop_closure"];
  EXPECT_GE(with["appearance"]["accepted"].get<int>(), 1);
  EXPECT_TRUE(with["search_from_keyframe"].is_null());  // re-anchored: every keyframe in reach
  EXPECT_LT(report[true]["ate_rmse_m"].get<double>(), 0.03);
  EXPECT_EQ(report[false]["loop_closure"]["appearance"]["accepted"].get<int>(), 0);
  EXPECT_GT(report[false]["ate_rmse_m"].get<double>(), 0.1);
}

// Tags off along a corridor, ICP keeps its guess in the along-wall direction. From the nominal
// wheels that echo held the graph's wheel scale near 1; from the wheels with the offsets the
// frontend learns from ICP's observed directions (the first corner of the corridor, 40 s), the
// scale comes out near the simulator's truth and the trajectory follows.
TEST(SlamOffline, CalibratedIcpGuessRecoversTheWheelScaleWithoutTags) {
  const std::string& run = testing::SimulatedCorridor(3, 40.0);
  const sim::Scenario sc = sim::LoadScenario(sim::ResolveScenarioPath("corridor_loop"));
  const WheelParameters& truth = sc.wheels.truth;
  const WheelParameters& nominal = sc.wheels_nominal;
  const double true_scale = (truth.left_wheel_radius_m + truth.right_wheel_radius_m) /
                            (nominal.left_wheel_radius_m + nominal.right_wheel_radius_m);
  ASSERT_GT(true_scale, 1.01);  // the scenario's wheels are 1.6 % larger than nominal
  std::map<bool, nlohmann::json> report;
  for (bool calibrated : {true, false}) {
    pipeline::OfflineOptions o;
    o.run_dir = run;
    o.out_dir = TempDir(calibrated ? "guess-calibrated" : "guess-nominal");
    o.progress = false;
    o.write_pngs = false;
    o.build_map = false;
    o.overrides = {"use_landmarks=false",
                   std::string("icp_guess_calibrated=") + (calibrated ? "true" : "false")};
    report[calibrated] = pipeline::RunOffline(o).report;
  }
  auto scale = [&](bool calibrated, const char* estimate) {
    return report[calibrated]["odometry_calibration"][estimate]["wheel_radius_scale"].get<double>();
  };
  // The frontend's estimate does not depend on its own guess much, and is near the truth.
  EXPECT_NEAR(scale(true, "frontend_icp_guess"), true_scale, 0.01);
  EXPECT_NEAR(scale(false, "frontend_icp_guess"), true_scale, 0.01);
  // The window's: held near nominal by the echo, near the truth without it (measured 1.0109 and
  // 1.0033 against the truth's 1.0163).
  EXPECT_NEAR(scale(true, "window"), true_scale, 0.0065);
  EXPECT_LT(scale(false, "window"), true_scale - 0.008);
  EXPECT_LT(report[true]["ate_rmse_m"].get<double>(),
            0.8 * report[false]["ate_rmse_m"].get<double>());
  EXPECT_EQ(report[true]["loop_closure"]["false_accepted"].get<int>(), 0);
}

// Tags off, the corridor driven once and then half again: the revisit would give a closure at
// nearly every keyframe. Counted as independent, those closures (ICP holding its weak directions
// at the same prediction) held the global graph's wheel scale near nominal; one closure every
// loop_closure.min_keyframes_between_closures keyframes (default 10) lets it follow the truth.
// Measured: scale 1.0170 and ATE 0.022 m with the default, 1.0116 and 0.056 m with 1 (truth
// 1.0163).
TEST(SlamOffline, SpacedClosuresLetARevisitKeepTheWheelScaleWithoutTags) {
  const std::string run = TempDir("revisit") + "/run";
  sim::SimOptions so;
  so.seed = 1;
  so.out_dir = run;
  so.laps = 2;
  so.duration_s = 120.0;
  so.write_rgb = false;
  const sim::Scenario sc = sim::LoadScenario(sim::ResolveScenarioPath("corridor_loop"));
  sim::Simulate(sc, so);
  const double true_scale =
      (sc.wheels.truth.left_wheel_radius_m + sc.wheels.truth.right_wheel_radius_m) /
      (sc.wheels_nominal.left_wheel_radius_m + sc.wheels_nominal.right_wheel_radius_m);
  std::map<int, nlohmann::json> report;
  for (int spacing : {10, 1}) {
    pipeline::OfflineOptions o;
    o.run_dir = run;
    o.out_dir = TempDir("revisit-" + std::to_string(spacing));
    o.progress = false;
    o.write_pngs = false;
    o.build_map = false;
    o.overrides = {"use_landmarks=false"};
    if (spacing != 10) {
      o.overrides.push_back("loop_closure.min_keyframes_between_closures=" +
                            std::to_string(spacing));
    }
    report[spacing] = pipeline::RunOffline(o).report;
    EXPECT_EQ(report[spacing]["loop_closure"]["false_accepted"].get<int>(), 0) << spacing;
  }
  auto scale = [&](int spacing) {
    return report[spacing]["odometry_calibration"]["global_graph"]["wheel_radius_scale"]
        .get<double>();
  };
  EXPECT_NEAR(scale(10), true_scale, 0.003);
  EXPECT_LT(scale(1), true_scale - 0.003);
  // Far fewer closures (measured 18 against 161), and a better trajectory.
  std::vector<int64_t> accepted;
  for (const nlohmann::json& c : report[10]["loop_closure"]["closures"]) {
    if (c["accepted"].get<bool>() && c["by"] == "geometry") accepted.push_back(c["keyframe"]);
  }
  ASSERT_GE(accepted.size(), 5u);
  EXPECT_LT(accepted.size() * 3, report[1]["loop_closure"]["accepted"].get<size_t>());
  EXPECT_LT(report[10]["ate_rmse_m"].get<double>(), 0.6 * report[1]["ate_rmse_m"].get<double>());
}

// ICP odometry without tags over 40 s of the corridor: the default tracking ICP against the same
// without its three defences at depth edges, which all tilt the keyframes' yaw when missing: the
// gross-outlier cutoff (IcpConfig::kernel_cutoff_widths; pairs across a door recess's depth
// step), the footprint-sized projective search (KeyframeFrontendConfig::icp_window_from_footprint;
// a 3x3 search pairs points beyond the keyframe's image with its border) and the mixed pixels at
// silhouettes (DepthToCloudConfig::flying_pixel_next_to_no_return). Measured rotation RPE 0.106
// deg/m default, 0.152 without the three (each alone costs less: they overlap at the edges).
TEST(SlamOffline, TrackingIcpEdgeDefencesKeepYaw) {
  const std::string& run = testing::SimulatedCorridor(3, 40.0);
  std::map<bool, nlohmann::json> report;
  for (bool defences : {true, false}) {
    pipeline::OfflineOptions o;
    o.run_dir = run;
    o.out_dir = TempDir(defences ? "defences" : "no-defences");
    o.mode = "icp";
    o.progress = false;
    o.write_pngs = false;
    o.build_map = false;
    o.overrides = {"use_landmarks=false"};
    if (!defences) {
      o.overrides.insert(o.overrides.end(),
                         {"icp.kernel_cutoff_widths=0", "icp_window_from_footprint=false",
                          "icp_cloud.flying_pixel_next_to_no_return=false"});
    }
    report[defences] = pipeline::RunOffline(o).report;
  }
  const double with = report[true]["rpe_rot_deg_per_m"].get<double>();
  const double without = report[false]["rpe_rot_deg_per_m"].get<double>();
  std::printf("rotation RPE %.3f deg/m with the edge defences, %.3f without\n", with, without);
  EXPECT_LT(with, 0.8 * without);
  EXPECT_LT(report[true]["rpe_trans_m_per_m"].get<double>(), 0.01);
}

// Keeps the first n frames of a run's image list (depth.txt, rgb.txt), comments kept.
void KeepFirstFrames(const std::string& list, size_t n) {
  std::ifstream in(list);
  std::string text, line;
  size_t frames = 0;
  while (std::getline(in, line)) {
    const bool frame = !line.empty() && line[0] != '#';
    if (frame && frames++ >= n) continue;
    text += line + "\n";
  }
  in.close();
  std::ofstream(list) << text;
}

// The keyframe's ICP target at the Kinect's full 640x480 (icp_target_max_width_px, default)
// against one at the 160 px of the frames' ICP clouds: ICP odometry over the first 350 frames of
// 7-Scenes, the keyframes refined at the target's width as well (measured: 0.036 against
// 0.049 m; 700 frames 0.037 against 0.058 m). Release only:
// under the sanitizers the two runs would take minutes.
TEST(SlamOffline, FullResolutionIcpTargetImprovesSevenScenesOdometry) {
#ifdef TOFSLAM_SANITIZED
  GTEST_SKIP() << "two 350-frame 640x480 runs are too slow under the sanitizers";
#endif
  const std::string src = std::string(TOFSLAM_SHARED_DATA) + "/7scenes_redkitchen_seq01";
  if (!fs::exists(src + "/frame-000000.depth.png")) GTEST_SKIP() << "no 7-Scenes frames in " << src;
  const std::string run = TempDir("7scenes") + "/run";
  Import7Scenes(src, run);
  KeepFirstFrames(run + "/depth.txt", 350);
  KeepFirstFrames(run + "/rgb.txt", 350);
  auto ate = [&](const std::string& target_width) {
    pipeline::OfflineOptions o;
    o.run_dir = run;
    o.out_dir = TempDir("7scenes-out");
    o.mode = "icp";
    o.progress = false;
    o.build_map = false;
    o.threads = 2;
    o.overrides = {"icp_target_max_width_px=" + target_width};
    const pipeline::OfflineResult r = pipeline::RunOffline(o);
    EXPECT_EQ(r.trajectory.size(), 350u);
    return r.report["ate_rmse_m"].get<double>();
  };
  const double full = ate("640"), coarse = ate("160");
  std::printf("7-Scenes 350 frames, icp: target 640 px ATE %.4f m, 160 px %.4f m\n", full, coarse);
  EXPECT_LT(full, 0.85 * coarse);
  EXPECT_LT(full, 0.045);
}

// The keyframes' ICP measurement refined at the target's width (icp_refine_keyframes, default):
// the room without tags through a 160x120 depth camera, frames decimated to 80 px and the
// keyframe targets at 160 px. The keyframe chain gets the fine grid's accuracy; a refinement
// its deviation gate rejects leaves the tracked measurement, exactly as with the refinement off.
TEST(SlamOffline, KeyframeIcpRefinedAtTheTargetWidthImprovesOdometry) {
  const std::string run = TempDir("room-160") + "/run";
  sim::Scenario sc = sim::LoadScenario(sim::ResolveScenarioPath("room"));
  sc.tof.intrinsics = sim::IntrinsicsFromFov(160, 120, 58.0 * M_PI / 180.0);
  sc.has_rgb = false;
  sim::SimOptions so;
  so.seed = 2;
  so.out_dir = run;
  so.duration_s = 12.0;
  sim::Simulate(sc, so);
  auto run_with = [&](const std::string& name, std::vector<std::string> overrides) {
    pipeline::OfflineOptions o;
    o.run_dir = run;
    o.out_dir = TempDir(name);
    o.mode = "icp";
    o.progress = false;
    o.write_pngs = false;
    o.build_map = false;
    o.overrides = {"use_landmarks=false", "icp_max_width_px=80", "icp_target_max_width_px=160"};
    o.overrides.insert(o.overrides.end(), overrides.begin(), overrides.end());
    return pipeline::RunOffline(o).report;
  };
  std::map<bool, nlohmann::json> report;
  report[true] = run_with("refined", {"icp_refine_keyframes=true"});
  report[false] = run_with("tracked", {"icp_refine_keyframes=false"});
  // A refinement beyond its deviation gate leaves the tracked measurement: all of them here.
  const nlohmann::json gated = run_with("gated", {"icp_refine_max_deviation_m=0.000001"});
  const nlohmann::json& icp = report[true]["icp"];
  const int keyframes = report[true]["keyframes"].get<int>();
  std::printf("room 160x120, icp: refined ATE %.4f m (%d of %d keyframes), tracked %.4f m\n",
              report[true]["ate_rmse_m"].get<double>(), icp["keyframes_refined"].get<int>(),
              keyframes, report[false]["ate_rmse_m"].get<double>());
  EXPECT_GE(icp["keyframes_refined"].get<int>(), keyframes * 9 / 10);
  EXPECT_EQ(report[false]["icp"]["keyframes_refined"].get<int>(), 0);
  EXPECT_LT(report[true]["ate_rmse_m"].get<double>(),
            0.8 * report[false]["ate_rmse_m"].get<double>());
  EXPECT_EQ(gated["icp"]["keyframes_refined"].get<int>(), 0);
  EXPECT_GE(gated["icp"]["keyframe_refinements_rejected"].get<int>(), keyframes * 9 / 10);
  EXPECT_EQ(gated["ate_rmse_m"].get<double>(), report[false]["ate_rmse_m"].get<double>());
}

// A corrupt depth frame stops the run at that frame with the same error, whether it was decoded
// on the pipeline's thread or by one of the prefetch workers (which run ahead of it).
// A corrupt depth frame (decoded on a prefetch worker) and a corrupt colour image (decoded by
// the keyframe completion thread): the same error as with one thread, and no output.
TEST(SlamOffline, CorruptFrameGivesTheSameErrorWithTwoThreads) {
  for (const std::string stream : {"depth", "rgb"}) {
    SCOPED_TRACE(stream);
    const std::string run = testing::WriteTinyRun("corrupt-threads-" + stream);
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(run + "/" + stream))
      names.insert(e.path().string());
    // The fifth depth frame; every colour image (the first keyframe decodes the nearest one).
    if (stream == "depth") testing::WriteAll(*std::next(names.begin(), 4), "not a png");
    if (stream == "rgb")
      for (const std::string& name : names) testing::WriteAll(name, "not a png");
    std::map<int, std::string> error;
    for (int threads : {1, 2}) {
      pipeline::OfflineOptions o;
      o.run_dir = run;
      o.out_dir = TempDir("corrupt-" + stream + std::to_string(threads));
      o.progress = false;
      o.threads = threads;
      try {
        pipeline::RunOffline(o);
        ADD_FAILURE() << "no error with " << threads << " threads";
      } catch (const InputError& e) {
        error[threads] = e.what();
      }
      EXPECT_FALSE(fs::exists(o.out_dir + "/report.json")) << threads;
    }
    EXPECT_NE(error[1].find(stream == "depth" ? "depth.txt:6:" : "rgb.txt:"), std::string::npos)
        << error[1];
    EXPECT_EQ(error[1], error[2]);
  }
}

TEST(SlamOffline, MissingCalibrationKeyAndUnwritableOutputAreClearErrors) {
  const std::string run = TempDir("nokey") + "/run";
  fs::create_directories(run);
  fs::copy(CorridorRun() + "/run.yaml", run + "/run.yaml");
  fs::copy(CorridorRun() + "/depth.txt", run + "/depth.txt");
  {
    // Remove the intrinsics' focal length fx_px... by renaming the required 'intrinsics' key.
    std::ifstream in(run + "/run.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string y = ss.str();
    const size_t p = y.find("intrinsics:");
    ASSERT_NE(p, std::string::npos);
    y.replace(p, 11, "intrinsix:");
    std::ofstream(run + "/run.yaml", std::ios::trunc) << y;
  }
  pipeline::OfflineOptions o;
  o.run_dir = run;
  o.out_dir = TempDir("nokeyout");
  o.progress = false;
  try {
    pipeline::RunOffline(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run.yaml:"), std::string::npos) << e.what();
  }
  EXPECT_EQ(FileCount(o.out_dir), 0u);

  o.run_dir = CorridorRun();
  const std::string file = TempDir("notadir") + "/file";
  std::ofstream(file) << "x";
  o.out_dir = file + "/out";  // below a regular file: cannot be created
  EXPECT_THROW(pipeline::RunOffline(o), std::runtime_error);
}

}  // namespace
}  // namespace tofslam
