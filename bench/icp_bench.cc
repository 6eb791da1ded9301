// ICP bench: (a) simulated 64x48 corridor pairs at offsets up to 10 cm / 5 deg, (b) real 7-Scenes
// pairs at 640x480 and 160x120, (c) the real LiDAR pair, (d) ICP odometry over the 700 7-Scenes
// frames (ATE after SE(3) alignment, own Umeyama until apps/eval/trajectory_metrics.h lands).
// Prints ms per registration and the error against ground truth. --export DIR writes the same
// pairs (clouds with normals, ground truth, our figures) for scripts/bench_icp_peers.sh.
//   build/bin/icp_bench [--pairs 200] [--export DIR] [--skip-odometry] [--only
//   sim|sim-default|simrun|7scenes|lidar|odometry]
//                       [--list-failures] [--set key=value]... [--sim-seed N] [--tof-cloud]
//   --set: the default against a variant with these IcpConfig fields (the keys of the pipeline
//   config's icp: section, frontend/frontend_config_fields.h); --sim-seed: other pairs.
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "bench/icp_ply_reader.h"
#include "frontend/depth_to_cloud.h"
#include "frontend/frontend_config_fields.h"
#include "frontend/icp_normals.h"
#include "frontend/icp_odometry.h"
#include "frontend/icp_registration.h"
#include "frontend/point_selection.h"
#include "sensors/atomic_file.h"
#include "sensors/io/image_io.h"
#include "sensors/io/run_reader.h"
#include "test/frontend/icp_synthetic_scene.h"

using namespace tofslam;
using namespace tofslam::frontend;

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * v.size()))];
}

struct Case {
  std::string name, group;
  PointCloud source, target;
  std::optional<CameraIntrinsics> grid;  // for projective association
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  // How far off the guess may be (the offsets' distribution), when the pairs know it.
  std::optional<Matrix6d> guess_covariance;
  double max_corr_m = 0.25;
};

struct Outcome {
  double ms = 0, t_err = 0, r_err = 0;
  // The error without its components along the reported degenerate directions (what ICP claims
  // to measure): tangent error Log(T_est^-1 T_true) minus its projection on their span.
  double t_err_observed = 0, r_err_observed = 0;
  // Signed error in the observed directions: Log(T_est^-1 T_true) without its components along
  // the reported degenerate directions (there it is the guess's own offset), camera axes [m, rad].
  Vector6d error_observed = Vector6d::Zero();
  bool converged = false;
  int iterations = 0;
  size_t degenerate = 0;
  double min_eigenvalue = 0.0;  // of the normalized Hessian
  std::string reason;
};

bool g_list_failures = false;  // --list-failures: print every pair outside the tolerance

Outcome RunCase(const IcpConfig& cfg, const Case& c, int repeats, bool use_guess_covariance) {
  const IcpRegistration reg(cfg);
  Outcome o;
  IcpResult r;
  const double t0 = Now();
  for (int k = 0; k < repeats; ++k) {
    const IcpTarget target = reg.PrepareTarget(c.target, c.grid);  // counted: part of every call
    r = use_guess_covariance && c.guess_covariance
            ? reg.Align(c.source, target, c.guess, *c.guess_covariance)
            : reg.Align(c.source, target, c.guess);
  }
  o.ms = (Now() - t0) * 1000.0 / repeats;
  const Eigen::Isometry3d d = r.T_target_source.inverse() * c.T_target_source;
  o.t_err = TranslationNorm(d);
  o.r_err = RotationAngle(d);
  Vector6d e = LogSE3(d);
  std::vector<Vector6d> basis;  // Gram-Schmidt over the degenerate directions
  for (Vector6d v : r.degenerate_directions) {
    for (const auto& b : basis) v -= b.dot(v) * b;
    if (v.norm() > 1e-9) basis.push_back(v.normalized());
  }
  for (const auto& b : basis) e -= b.dot(e) * b;
  o.error_observed = e;
  o.t_err_observed = e.head<3>().norm();
  o.r_err_observed = e.tail<3>().norm();
  o.converged = r.converged;
  o.iterations = r.iterations;
  o.degenerate = r.degenerate_directions.size();
  o.min_eigenvalue = r.hessian_eigenvalues(0);
  o.reason = r.reason;
  return o;
}

// "a +- sa, b +- sb, c +- sc" with the given number format.
std::string Triple(const Eigen::Vector3d& v, const Eigen::Vector3d& se, const char* fmt) {
  std::string out;
  char buf[64];
  for (int k = 0; k < 3; ++k) {
    const std::string f = std::string(k ? ", " : "") + fmt + " +- " + fmt;
    std::snprintf(buf, sizeof(buf), f.c_str(), v(k), se(k));
    out += buf;
  }
  return out;
}

struct Variant {
  std::string name;
  IcpConfig cfg;
  bool use_guess_covariance = true;  // pass Case::guess_covariance to Align when the pairs have one
};

void PrintTable(const std::string& title, const std::vector<Case>& cases,
                const std::vector<Variant>& variants, int repeats, double ok_t, double ok_r,
                std::map<std::string, std::vector<Outcome>>* keep) {
  std::printf("\n## %s (%zu pairs)\n", title.c_str(), cases.size());
  std::printf(
      "| variant | median ms | p90 ms | within %.0f mm / %.1f deg | converged | median t err mm | "
      "median r err deg | p99 t err mm | "
      "flagged degenerate | within, unflagged pairs | within, observed directions | median "
      "iterations "
      "|\n",
      ok_t * 1000, ok_r * 180 / M_PI);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> bias_lines;
  for (const auto& v : variants) {
    std::vector<double> ms, te, re, its;
    int ok = 0, conv = 0, flagged = 0, ok_unflagged = 0, ok_observed = 0;
    std::vector<Outcome> outs;
    for (const auto& c : cases) {
      IcpConfig cfg = v.cfg;
      cfg.max_correspondence_m = c.max_corr_m;
      const Outcome o = RunCase(cfg, c, repeats, v.use_guess_covariance);
      outs.push_back(o);
      ms.push_back(o.ms);
      te.push_back(o.t_err * 1000);
      re.push_back(o.r_err * 180 / M_PI);
      its.push_back(o.iterations);
      const bool within = o.t_err <= ok_t && o.r_err <= ok_r;
      ok += within;
      conv += o.converged;
      flagged += o.degenerate > 0;
      ok_unflagged += within && o.degenerate == 0;
      ok_observed += o.t_err_observed <= ok_t && o.r_err_observed <= ok_r;
      if (g_list_failures && !within) {
        std::printf(
            "  outside: %s [%s] offset %.1f mm / %.2f deg -> error %.1f mm / %.2f deg, %s, %d it, "
            "%zu degenerate, min eigenvalue %.4f (%s)\n",
            c.name.c_str(), v.name.c_str(), TranslationNorm(c.T_target_source) * 1000,
            RotationAngle(c.T_target_source) * 180 / M_PI, o.t_err * 1000, o.r_err * 180 / M_PI,
            o.converged ? "converged" : "not converged", o.iterations, o.degenerate,
            o.min_eigenvalue, o.reason.c_str());
      }
    }
    if (keep) (*keep)[v.name] = outs;
    // Bias: the mean signed error and its standard error. A bias small against the tolerance
    // still builds up as drift when ICP poses are chained, which the within-tolerance figure hides.
    if (outs.size() >= 2) {
      Vector6d mean = Vector6d::Zero(), var = Vector6d::Zero();
      for (const auto& o : outs) mean += o.error_observed;
      mean /= outs.size();
      for (const auto& o : outs) var += (o.error_observed - mean).cwiseAbs2();
      const Vector6d se = (var / (outs.size() - 1) / outs.size()).cwiseSqrt();
      const double mdeg = 180 / M_PI * 1000;
      bias_lines.push_back("  mean signed error in the observed directions, " + v.name + ": t [" +
                           Triple(mean.head<3>() * 1000, se.head<3>() * 1000, "%.2f") +
                           "] mm, r [" +
                           Triple(mean.tail<3>() * mdeg, se.tail<3>() * mdeg, "%.1f") +
                           "] mdeg (+- standard error; camera axes x right, y down, z forward)");
    }
    const int unflagged = static_cast<int>(cases.size()) - flagged;
    std::printf(
        "| %s | %.3f | %.3f | %.1f %% | %d/%zu | %.2f | %.3f | %.1f | %d | %.1f %% | %.1f %% | "
        "%.0f "
        "|\n",
        v.name.c_str(), Median(ms), Percentile(ms, 0.9), 100.0 * ok / cases.size(), conv,
        cases.size(), Median(te), Median(re), Percentile(te, 0.99), flagged,
        unflagged > 0 ? 100.0 * ok_unflagged / unflagged : 0.0, 100.0 * ok_observed / cases.size(),
        Median(its));
  }
  for (const auto& l : bias_lines) std::printf("%s\n", l.c_str());
  std::fflush(stdout);
}

// --sim-seed: another set of simulated pairs (scenes, camera poses, offsets and noise).
constexpr uint32_t kDefaultSimSeed = 2024;
uint32_t g_sim_seed = kDefaultSimSeed;
// --tof-cloud: 7-Scenes pairs and odometry with the DepthToCloud defaults (points on their local
// planes, line-of-sight normals) instead of icp_odometry's (IcpOdometryConfig: both off).
bool g_tof_cloud = false;
DepthToCloudConfig SevenScenesCloud() {
  return g_tof_cloud ? DepthToCloudConfig() : IcpOdometryConfig().cloud;
}

// The same pairs once per DepthToCloud setting in `clouds` (rendered once); the DepthToCloud time
// printed is the first setting's.
std::vector<std::vector<Case>> SimCases(int n, const std::vector<DepthToCloudConfig>& clouds) {
  const TofParameters tof = testing::SyntheticTof64x48();
  std::mt19937 rng(g_sim_seed);
  const uint32_t first_scene = g_sim_seed == kDefaultSimSeed ? 100u : g_sim_seed * 1000u;
  std::vector<std::vector<Case>> cases(clouds.size());
  std::vector<double> d2c_ms;
  for (int i = 0; i < n; ++i) {
    const uint32_t seed = first_scene + i;
    Case c;
    c.name = "sim_" + std::to_string(i);
    c.group = "sim64x48";
    c.T_target_source = testing::RandomOffset(rng, 0.10, 5.0 * M_PI / 180.0);
    c.guess_covariance = testing::RandomOffsetCovariance(0.10, 5.0 * M_PI / 180.0);
    const auto scene = testing::MakeCorridor(seed);
    const Eigen::Isometry3d T_wt = testing::CorridorCameraPose(seed);
    const DepthFrame ft = testing::RenderDepth(scene, tof, T_wt, {}, seed);
    const DepthFrame fs =
        testing::RenderDepth(scene, tof, T_wt * c.T_target_source, {}, seed + 5000);
    c.grid = tof.intrinsics;
    for (size_t k = 0; k < clouds.size(); ++k) {
      const double t0 = Now();
      c.target = DepthToCloud(ft, tof, clouds[k]);
      if (k == 0) d2c_ms.push_back((Now() - t0) * 1000);
      c.source = DepthToCloud(fs, tof, clouds[k]);
      cases[k].push_back(c);
    }
  }
  std::printf("DepthToCloud 64x48 (with normals): median %.3f ms\n", Median(d2c_ms));
  return cases;
}

// (a2) Pairs from a run of the project's simulator (sensors/sim: PMD phase model, amplitude-
// dependent noise, flying pixels from mixed returns, the corridor_loop world): depth frames i and
// i + gap, the ground-truth relative camera pose, and a guess off by up to 10 cm / 5 deg.
const std::string kSimRun = std::string(TOFSLAM_DATASETS) + "/runs/corridor_s1";

// As SimCases: the same pairs once per DepthToCloud setting, each depth frame read once.
std::vector<std::vector<Case>> SimRunCases(const std::string& dir, int n, int gap,
                                           const std::vector<DepthToCloudConfig>& clouds) {
  const RunReader run = RunReader::Open(dir);
  if (run.groundtruth().empty() || static_cast<int>(run.depth().size()) <= gap)
    throw std::runtime_error(dir + ": needs depth frames and ground truth");
  const TofParameters& tof = run.config().tof;
  std::mt19937 rng(g_sim_seed);
  std::vector<std::vector<Case>> cases(clouds.size());
  const int frames = static_cast<int>(run.depth().size()) - gap;
  for (int k = 0; k < n; ++k) {
    const int i = static_cast<int>(static_cast<long>(k) * frames / n);
    Case c;
    c.name = "simrun_" + std::to_string(i);
    c.group = "simrun64x48";
    const Eigen::Isometry3d T_w_t = *GroundTruthCameraAt(run, run.depth()[i].stamp);
    const Eigen::Isometry3d T_w_s = *GroundTruthCameraAt(run, run.depth()[i + gap].stamp);
    c.T_target_source = T_w_t.inverse() * T_w_s;
    c.guess = c.T_target_source * testing::RandomOffset(rng, 0.10, 5.0 * M_PI / 180.0);
    c.guess_covariance = testing::RandomOffsetCovariance(0.10, 5.0 * M_PI / 180.0);
    c.grid = tof.intrinsics;
    const DepthFrame ft = run.LoadDepthFrame(i), fs = run.LoadDepthFrame(i + gap);
    std::vector<Case> per_cloud;
    for (const DepthToCloudConfig& cloud : clouds) {
      c.target = DepthToCloud(ft, tof, cloud);
      c.source = DepthToCloud(fs, tof, cloud);
      if (c.target.empty() || c.source.empty()) break;  // inside a depth gap
      per_cloud.push_back(c);
    }
    if (per_cloud.size() != clouds.size()) continue;
    for (size_t k = 0; k < clouds.size(); ++k) cases[k].push_back(std::move(per_cloud[k]));
  }
  return cases;
}

const std::string k7Scenes = std::string(TOFSLAM_SHARED_DATA) + "/7scenes_redkitchen_seq01";

TofParameters Tof7Scenes() {
  TofParameters tof;
  tof.intrinsics.width_px = 640;
  tof.intrinsics.height_px = 480;
  tof.intrinsics.fx_px = tof.intrinsics.fy_px = 585.0;
  tof.intrinsics.cx_px = 320.0;
  tof.intrinsics.cy_px = 240.0;
  tof.depth_scale_per_m = 1000.0;
  tof.min_range_m = 0.2;
  tof.max_range_m = 6.0;
  return tof;
}

std::string FramePath(int i, const char* suffix) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/frame-%06d.%s", i, suffix);
  return k7Scenes + buf;
}

Eigen::Isometry3d ReadPose7Scenes(int i) {
  std::ifstream in(FramePath(i, "pose.txt"));
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> M(r, c);
  if (!in) throw std::runtime_error(FramePath(i, "pose.txt") + ": cannot read 4x4 pose");
  return Orthonormalized(Eigen::Isometry3d(M));
}

bool Have7Scenes() { return std::ifstream(FramePath(0, "depth.png")).good(); }

std::vector<Case> SevenScenesCases(int decimation, int step, int count) {
  std::vector<Case> cases;
  const TofParameters tof = Tof7Scenes();
  DepthToCloudConfig dc = SevenScenesCloud();
  dc.decimation = decimation;
  std::vector<double> d2c_ms;
  for (int k = 0; k < count; ++k) {
    const int i = k * (690 / count);
    Case c;
    c.name = "7s_d" + std::to_string(decimation) + "_" + std::to_string(i);
    c.group = decimation == 1 ? "7scenes640x480" : "7scenes160x120";
    DepthFrame ft, fs;
    ft.depth = ReadDepthPng(FramePath(i, "depth.png"));
    fs.depth = ReadDepthPng(FramePath(i + step, "depth.png"));
    const double t0 = Now();
    c.target = DepthToCloud(ft, tof, dc);
    d2c_ms.push_back((Now() - t0) * 1000);
    c.source = DepthToCloud(fs, tof, dc);
    c.grid = DecimatedIntrinsics(tof.intrinsics, decimation);
    c.T_target_source = ReadPose7Scenes(i).inverse() * ReadPose7Scenes(i + step);
    c.max_corr_m = 0.15;
    cases.push_back(std::move(c));
  }
  std::printf("DepthToCloud 640x480 decimation %d: median %.2f ms, %zu points\n", decimation,
              Median(d2c_ms), cases.empty() ? size_t{0} : cases[0].target.size());
  return cases;
}

const std::string kLidar = std::string(TOFSLAM_SHARED_DATA) + "/small_gicp_lidar_pair";

std::vector<Case> LidarCases() {
  Case c;
  c.name = "lidar";
  c.group = "lidar";
  PointCloud s, t;
  s.points = bench::ReadPlyVertices(kLidar + "/source.ply");
  t.points = bench::ReadPlyVertices(kLidar + "/target.ply");
  const double t0 = Now();
  c.source = VoxelDownsample(s, 0.25);
  c.target = VoxelDownsample(t, 0.25);
  EstimateNormalsKnn(&c.source, 10);
  EstimateNormalsKnn(&c.target, 10);
  std::printf("LiDAR: %zu / %zu points -> voxel 0.25 m + normals: %zu / %zu points in %.1f ms\n",
              s.size(), t.size(), c.source.size(), c.target.size(), (Now() - t0) * 1000);
  std::ifstream in(kLidar + "/T_target_source.txt");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) in >> M(r, k);
  if (!in) throw std::runtime_error(kLidar + "/T_target_source.txt: cannot read");
  c.T_target_source = Orthonormalized(Eigen::Isometry3d(M));
  c.max_corr_m = 1.0;
  return {c};
}

// Umeyama SE(3) alignment (no scale) of est onto gt; returns the RMSE of the aligned positions.
double AlignedAte(const std::vector<Eigen::Vector3d>& gt, const std::vector<Eigen::Vector3d>& est) {
  const size_t n = gt.size();
  Eigen::Vector3d mg = Eigen::Vector3d::Zero(), me = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mg += gt[i];
    me += est[i];
  }
  mg /= n;
  me /= n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) S += (gt[i] - mg) * (est[i] - me).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  double sum = 0;
  for (size_t i = 0; i < n; ++i) sum += (gt[i] - (R * (est[i] - me) + mg)).squaredNorm();
  return std::sqrt(sum / n);
}

void Odometry() {
  const TofParameters tof = Tof7Scenes();
  std::vector<DepthFrame> frames;
  std::vector<Eigen::Vector3d> gt;
  Eigen::Isometry3d T0 = ReadPose7Scenes(0);
  for (int i = 0; i < 700; ++i) {
    DepthFrame f;
    f.depth = ReadDepthPng(FramePath(i, "depth.png"));
    frames.push_back(std::move(f));
    gt.push_back(ReadPose7Scenes(i).translation());
  }
  std::printf(
      "\n## ICP odometry, 7-Scenes redkitchen, 700 frames from 640x480 (PNG decoding excluded; the "
      "app includes it)\n");
  std::printf(
      "| mode | association | grid | budget | ATE RMSE cm | frames/s | failures | keyframes "
      "|\n|---|---|---|---|---|---|---|---|\n");
  struct Setup {
    IcpOdometryMode mode;
    IcpAssociation assoc;
    int decimation;
    int budget;
  };
  const std::vector<Setup> setups = {
      {IcpOdometryMode::kFrameToKeyframe, IcpAssociation::kProjective, 4, 400},
      {IcpOdometryMode::kFrameToFrame, IcpAssociation::kProjective, 4, 400},
      {IcpOdometryMode::kFrameToKeyframe, IcpAssociation::kKdTree, 4, 400},
      {IcpOdometryMode::kFrameToKeyframe, IcpAssociation::kProjective, 4, 1000},
      {IcpOdometryMode::kFrameToKeyframe, IcpAssociation::kProjective, 2, 1000},
  };
  for (const auto& s : setups) {
    IcpOdometryConfig cfg;
    cfg.mode = s.mode;
    cfg.icp.association = s.assoc;
    cfg.cloud = SevenScenesCloud();
    cfg.cloud.decimation = s.decimation;
    cfg.icp.selection.budget = s.budget;
    cfg.icp.max_correspondence_m = 0.15;
    IcpOdometry odo(cfg, tof, T0);
    std::vector<Eigen::Vector3d> est;
    int failures = 0, kfs = 0;
    const double t0 = Now();
    for (const auto& f : frames) {
      const IcpOdometryFrame r = odo.Process(f);
      est.push_back(r.T_world_cam.translation());
      failures += !r.registered;
      kfs += r.new_keyframe;
    }
    const double secs = Now() - t0;
    std::printf("| %s | %s | %dx%d | %d | %.2f | %.1f | %d | %d |\n",
                s.mode == IcpOdometryMode::kFrameToKeyframe ? "keyframe" : "frame",
                ToString(s.assoc).c_str(), 640 / s.decimation, 480 / s.decimation, s.budget,
                AlignedAte(gt, est) * 100, frames.size() / secs, failures - 1, kfs);
    std::fflush(stdout);
  }
}

void Export(const std::string& dir, const std::vector<Case>& cases,
            const std::vector<Outcome>& ours) {
  EnsureDirectory(dir);
  static std::string manifest =
      "# name group max_corr_m gt(3x4 row-major) ours_ms ours_t_err_m ours_r_err_rad guess(3x4 "
      "row-major)\n";
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    auto write = [&](const PointCloud& pc, const std::string& file) {
      std::string s;
      s.reserve(pc.size() * 60);
      char buf[160];
      for (size_t i = 0; i < pc.size(); ++i) {
        const auto& p = pc.points[i];
        const auto& n = pc.normals[i];
        std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f %.5f %.5f %.5f\n", p.x(), p.y(), p.z(),
                      n.x(), n.y(), n.z());
        s += buf;
      }
      WriteFileAtomic(dir + "/" + file, s);
    };
    write(c.source, c.name + "_src.xyzn");
    write(c.target, c.name + "_tgt.xyzn");
    char buf[512];
    const Eigen::Matrix4d M = c.T_target_source.matrix();
    std::snprintf(buf, sizeof buf, "%s %s %.3f", c.name.c_str(), c.group.c_str(), c.max_corr_m);
    manifest += buf;
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 4; ++q) {
        std::snprintf(buf, sizeof buf, " %.9f", M(r, q));
        manifest += buf;
      }
    std::snprintf(buf, sizeof buf, " %.5f %.6f %.6f", ours[k].ms, ours[k].t_err, ours[k].r_err);
    manifest += buf;
    const Eigen::Matrix4d G = c.guess.matrix();
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 4; ++q) {
        std::snprintf(buf, sizeof buf, " %.9f", G(r, q));
        manifest += buf;
      }
    manifest += "\n";
  }
  WriteFileAtomic(dir + "/manifest.txt", manifest);  // rewritten with every group added
}

}  // namespace

int main(int argc, char** argv) {
  int pairs = 200;
  std::string export_dir, only;
  bool odometry = true;
  IcpConfig custom;
  bool have_custom = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--pairs" && i + 1 < argc)
      pairs = std::atoi(argv[++i]);
    else if (a == "--list-failures")
      g_list_failures = true;
    else if (a == "--tof-cloud")
      g_tof_cloud = true;
    else if (a == "--sim-seed" && i + 1 < argc)
      g_sim_seed = static_cast<uint32_t>(std::atoi(argv[++i]));
    else if (a == "--export" && i + 1 < argc)
      export_dir = argv[++i];
    else if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else if (a == "--skip-odometry")
      odometry = false;
    else if (a == "--set" && i + 1 < argc) {
      have_custom = true;
      try {
        ApplyConfigOverride(argv[++i], &custom);  // the keys of the pipeline config's icp: section
      } catch (const std::exception& e) {
        std::fprintf(stderr, "icp_bench: %s\n", e.what());
        return 2;
      }
    } else {
      std::fprintf(stderr,
                   "usage: icp_bench [--pairs N] [--export DIR] [--only "
                   "sim|sim-default|simrun|7scenes|lidar|odometry] [--skip-odometry] "
                   "[--list-failures] [--set "
                   "key=value]... [--sim-seed N] [--tof-cloud]\n");
      return 2;
    }
  }
  try {
    if (!export_dir.empty()) {
      EnsureDirectory(export_dir);
    }
    IcpConfig plane_proj;  // the default: point-to-plane, Huber, projective association
    IcpConfig plane_kd;
    plane_kd.association = IcpAssociation::kKdTree;
    IcpConfig p2p;
    p2p.method = IcpMethod::kPointToPointSvd;
    p2p.association = IcpAssociation::kKdTree;
    IcpConfig plane_tukey = plane_proj;
    plane_tukey.kernel = RobustKernel::kTukey;
    std::vector<Variant> all = {{"point-to-plane huber, projective (default)", plane_proj},
                                {"point-to-plane huber, kd-tree", plane_kd},
                                {"point-to-plane tukey, projective", plane_tukey},
                                {"point-to-point SVD (paper eqs. 7-13), kd-tree", p2p}};
    if (have_custom) all = {all[0], {"custom (--set)", custom}};
    std::map<std::string, std::vector<Outcome>> kept;
    // The cloud settings the 64x48 tables compare: the default, and without each of its two
    // noise-related options (project_to_local_plane, line_of_sight_normals).
    DepthToCloudConfig no_planes, no_los, measured;
    no_planes.project_to_local_plane = false;
    no_los.line_of_sight_normals = false;
    measured.project_to_local_plane = false;
    measured.line_of_sight_normals = false;
    const std::vector<std::pair<std::string, DepthToCloudConfig>> clouds = {
        {"default clouds", DepthToCloudConfig()},
        {"points not on local planes", no_planes},
        {"normals without the line-of-sight correction", no_los},
        {"neither (measured points, least-squares normals)", measured}};
    std::vector<DepthToCloudConfig> cloud_list;
    for (const auto& c : clouds) cloud_list.push_back(c.second);
    IcpConfig buckets = plane_proj;
    buckets.selection.method = PointSelectionMethod::kNormalSpaceBuckets;
    // The default, and the default without the guess covariance / with bucketed selection.
    std::vector<Variant> ablation = {
        {"point-to-plane huber, projective (default)", plane_proj},
        {"default, guess covariance not passed (weak directions stay at the guess)", plane_proj,
         false},
        {"default, bucketed normal-space selection", buckets}};
    auto cloud_tables = [&](const std::string& what, const std::vector<std::vector<Case>>& sets,
                            int repeats) {
      for (size_t k = 1; k < clouds.size(); ++k)
        PrintTable(what + ", " + clouds[k].first, sets[k], {all[0]}, repeats, 0.02, M_PI / 180,
                   nullptr);
    };
    if (only == "sim-default") {  // the default variant alone on (a), repeated: for timing A/B
      const auto sets = SimCases(pairs, {DepthToCloudConfig()});
      PrintTable("(a) simulated 64x48 corridor pairs, default variant only, sim seed " +
                     std::to_string(g_sim_seed),
                 sets[0], {all[0]}, 20, 0.02, M_PI / 180, nullptr);
    }
    if (only.empty() || only == "sim") {
      const auto sets = SimCases(pairs, cloud_list);
      std::vector<Variant> v = all;
      if (!have_custom) v.insert(v.begin() + 1, ablation.begin() + 1, ablation.end());
      const std::string what =
          "(a) simulated 64x48 corridor pairs, offsets <= 10 cm / 5 deg, guess = identity, sim "
          "seed " +
          std::to_string(g_sim_seed);
      PrintTable(what, sets[0], v, 5, 0.02, M_PI / 180, &kept);
      cloud_tables("(a') the same pairs", sets, 5);
      if (!export_dir.empty()) Export(export_dir, sets[0], kept[all[0].name]);
    }
    if ((only.empty() || only == "sim" || only == "simrun") &&
        std::ifstream(kSimRun + "/depth.txt").good()) {
      const auto sets = SimRunCases(kSimRun, pairs, 6, cloud_list);
      const std::string what =
          "(a2) simulator run datasets/runs/corridor_s1, frames (i, i+6), guess = truth off by <= "
          "10 cm / 5 deg";
      PrintTable(what, sets[0], have_custom ? all : ablation, 3, 0.02, M_PI / 180, &kept);
      cloud_tables(what, sets, 3);
      if (!export_dir.empty()) Export(export_dir, sets[0], kept[all[0].name]);
    } else if (only == "simrun") {
      std::fprintf(stderr, "icp_bench: %s not found (scripts/bench.sh simulates it)\n",
                   kSimRun.c_str());
    }
    if ((only.empty() || only == "7scenes") && Have7Scenes()) {
      for (int dec : {4, 1}) {
        const auto cases = SevenScenesCases(dec, 5, dec == 1 ? 6 : 14);
        IcpConfig big = plane_proj;
        big.selection.budget = dec == 1 ? 2000 : 600;
        IcpConfig big_kd = big;
        big_kd.association = IcpAssociation::kKdTree;
        const std::vector<Variant> v = {{"point-to-plane huber, projective (default)", big},
                                        {"point-to-plane huber, kd-tree", big_kd}};
        PrintTable(std::string("(b) 7-Scenes pairs (i, i+5), ") +
                       (dec == 1 ? "640x480" : "160x120") +
                       ", guess = identity, error vs the KinectFusion reference",
                   cases, v, dec == 1 ? 1 : 5, 0.02, M_PI / 180, &kept);
        if (!export_dir.empty()) Export(export_dir, cases, kept[v[0].name]);
      }
    }
    if ((only.empty() || only == "lidar") && std::ifstream(kLidar + "/source.ply").good()) {
      const auto cases = LidarCases();
      IcpConfig lidar = plane_kd;
      lidar.selection.budget = 5000;
      lidar.min_sigma_m = 0.02;
      const std::vector<Variant> v = {{"point-to-plane huber, kd-tree", lidar}};
      PrintTable(
          "(c) LiDAR pair (small_gicp), voxel 0.25 m, guess = identity; tolerance 5 cm / 0.05 rad",
          cases, v, 3, 0.05, 0.05, &kept);
      if (!export_dir.empty()) Export(export_dir, cases, kept[v[0].name]);
    }
    if (odometry && (only.empty() || only == "odometry") && Have7Scenes()) Odometry();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "icp_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
