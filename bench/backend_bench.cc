// Backend speed: the sliding window's update time per keyframe (10-keyframe window, ~30 factors:
// odometry + ICP + planar prior per keyframe, plus tag observations and the marginalization
// prior), and whether it stays flat over a run ten times longer; and the relative-pose factors'
// analytic Jacobians against automatic differentiation. Counters:
//   median_ms      median AddKeyframe time over the measured keyframes
//   factors        residual blocks in the window at the end (approx.)
//   flat_ratio     (mean ms per keyframe over the last 10 % of a 10x longer run) /
//                  (mean ms per keyframe of the short run's steady part)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <numeric>
#include <random>

#include "backend/estimator.h"
#include "backend/pose_factors.h"
#include "sensors/geometry.h"

namespace {

using namespace tofslam;

// A robot driving a 4 m circle; a tag every 8 keyframes (kept in the landmark map), noisy odometry
// and ICP.
struct Run {
  std::vector<KeyframeMeasurements> keyframes;
  backend::EstimatorOptions options;
};

Run MakeRun(int n, uint32_t seed) {
  Run run;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  run.options.T_base_cam.linear() = R;
  run.options.T_base_cam.translation() = Eigen::Vector3d(0.1, 0, 0.3);
  run.options.has_initial_pose = true;
  const int per_loop = 80;
  auto truth = [&](int i) {
    const double a = 2 * M_PI * i / per_loop;
    return Se2ToSe3(4 * std::sin(a), 4 * (1 - std::cos(a)), a);
  };
  for (int k = 0; k < per_loop; k += 8) {
    Landmark l;
    l.id = k;
    l.T_world_tag = truth(k) * Se2ToSe3(1.5, 0, M_PI) * Eigen::Translation3d(0, 0, 0.3) *
                    Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ());
    run.options.landmarks.tags[k] = l;
  }
  Vector6d sigma;
  sigma << 0.01, 0.01, 0.002, 0.002, 0.002, 0.01;
  const Matrix6d info = sigma.cwiseAbs2().cwiseInverse().asDiagonal();
  auto noise = [&]() {
    Vector6d d;
    for (int k = 0; k < 6; ++k) d(k) = sigma(k) * g(rng);
    return ExpSE3(d);
  };
  for (int i = 0; i < n; ++i) {
    KeyframeMeasurements m;
    m.keyframe_id = i;
    m.stamp = 0.2 * i;
    if (i > 0) {
      const Eigen::Isometry3d rel = truth(i - 1).inverse() * truth(i);
      m.odometry = RelativePoseMeasurement{rel * noise(), info};
      m.icp = RelativePoseMeasurement{rel * noise(), info};
    }
    for (const auto& [id, tag] : run.options.landmarks.tags) {
      const Eigen::Isometry3d T_ct =
          (truth(i) * run.options.T_base_cam).inverse() * tag.T_world_tag;
      if (T_ct.translation().z() < 0.3 || T_ct.translation().norm() > 3.0) continue;
      LandmarkObservation o;
      o.tag_id = id;
      o.T_cam_tag = T_ct * noise();
      o.information = info;
      m.landmarks.push_back(o);
    }
    run.keyframes.push_back(m);
  }
  return run;
}

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

double Mean(const std::vector<double>& v, size_t from, size_t to) {
  return std::accumulate(v.begin() + from, v.begin() + to, 0.0) / std::max<size_t>(1, to - from);
}

// Argument 0: DENSE_NORMAL_CHOLESKY (the default), 1: SuiteSparse SPARSE_NORMAL_CHOLESKY.
void BM_WindowUpdate(benchmark::State& state) {
  const int n_short = 200;
  Run run = MakeRun(10 * n_short, 7);
  using Solver = backend::WindowConfig::LinearSolver;
  run.options.window.linear_solver = state.range(0) == 0 ? Solver::kDense : Solver::kSparse;
  state.SetLabel(state.range(0) == 0 ? "dense" : "sparse");
  for (auto _ : state) {
    (void)_;
    auto est = backend::CreateEstimator("window", run.options);
    std::vector<double> cpu;
    for (int i = 0; i < n_short; ++i) {
      const double c0 = ThreadCpuMs();
      est->AddKeyframe(run.keyframes[i]);
      if (i >= 20) cpu.push_back(ThreadCpuMs() - c0);
    }
    std::nth_element(cpu.begin(), cpu.begin() + cpu.size() / 2, cpu.end());
    state.counters["cpu_median_ms"] = cpu[cpu.size() / 2];
    std::vector<double> ms = est->Stats().solve_ms;
    std::vector<double> steady(ms.begin() + 20, ms.end());
    std::nth_element(steady.begin(), steady.begin() + steady.size() / 2, steady.end());
    state.counters["median_ms"] = steady[steady.size() / 2];
    const double short_mean = Mean(ms, 20, ms.size());
    auto est_long = backend::CreateEstimator("window", run.options);
    for (const auto& m : run.keyframes) est_long->AddKeyframe(m);
    const std::vector<double> ms_long = est_long->Stats().solve_ms;
    state.counters["flat_ratio"] =
        Mean(ms_long, ms_long.size() * 9 / 10, ms_long.size()) / short_mean;
    state.counters["mean_ms_short"] = short_mean;
    state.counters["mean_ms_long_tail"] = Mean(ms_long, ms_long.size() * 9 / 10, ms_long.size());
    const auto stats = est->Stats();
    int64_t total = 0;
    for (const auto& [k, v] : stats.factors) total += v;
    state.counters["factors_per_keyframe"] = static_cast<double>(total) / n_short;
    state.counters["landmark_factors"] =
        static_cast<double>(stats.factors.count("landmark") ? stats.factors.at("landmark") : 0);
  }
}
BENCHMARK(BM_WindowUpdate)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_KalmanUpdate(benchmark::State& state) {
  const Run run = MakeRun(2000, 7);
  for (auto _ : state) {
    (void)_;
    auto est = backend::CreateEstimator("kf", run.options);
    for (const auto& m : run.keyframes) est->AddKeyframe(m);
    std::vector<double> ms = est->Stats().solve_ms;
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    state.counters["median_ms"] = ms[ms.size() / 2];
  }
}
BENCHMARK(BM_KalmanUpdate)->Iterations(1)->Unit(benchmark::kMillisecond);

// One Evaluate with Jacobians of the odometry / ICP factor (Arg 0) and of the calibrated odometry
// factor (Arg 1), analytic against automatic differentiation, timed side by side in one run.
// Counters: analytic_ns, autodiff_ns, speedup (autodiff / analytic).
void BM_RelativePoseJacobians(benchmark::State& state) {
  const bool calibrated = state.range(0) == 1;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.3);
  Vector6d xi_a, xi_b, xi_m;
  for (int i = 0; i < 6; ++i) xi_a[i] = g(rng), xi_b[i] = g(rng), xi_m[i] = g(rng);
  const Eigen::Isometry3d Ta = ExpSE3(xi_a), Tb = ExpSE3(xi_b), T_meas = ExpSE3(xi_m);
  const Matrix6d info = 100.0 * Matrix6d::Identity();
  const Eigen::Matrix<double, 6, 3> G = 0.02 * Eigen::Matrix<double, 6, 3>::Ones();
  std::unique_ptr<ceres::CostFunction> analytic(
      calibrated ? backend::CalibratedOdometryFactor::Create(T_meas, info, G)
                 : backend::RelativePoseFactor::Create(T_meas, info));
  std::unique_ptr<ceres::CostFunction> automatic(
      calibrated ? backend::CalibratedOdometryFactor::CreateAutoDiff(T_meas, info, G)
                 : backend::RelativePoseFactor::CreateAutoDiff(T_meas, info));
  Eigen::Quaterniond qa(Ta.linear()), qb(Tb.linear());
  Eigen::Vector3d ta = Ta.translation(), tb = Tb.translation(), c(0.1, -0.2, 0.3);
  const double* params[5] = {ta.data(), qa.coeffs().data(), tb.data(), qb.coeffs().data(),
                             c.data()};
  double r[6], j0[18], j1[24], j2[18], j3[24], j4[18];
  double* jac[5] = {j0, j1, j2, j3, j4};
  auto time_ns = [&](const ceres::CostFunction& f) {
    constexpr int kEvaluations = 200000;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kEvaluations; ++i) {
      f.Evaluate(params, r, jac);
      benchmark::DoNotOptimize(r);
      benchmark::ClobberMemory();
    }
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
           kEvaluations;
  };
  for (auto _ : state) {
    (void)_;
    const double ad = time_ns(*automatic), an = time_ns(*analytic);
    state.counters["autodiff_ns"] = ad;
    state.counters["analytic_ns"] = an;
    state.counters["speedup"] = ad / an;
  }
}
BENCHMARK(BM_RelativePoseJacobians)->Arg(0)->Arg(1)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
