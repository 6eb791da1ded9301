#include "apps/pipeline/offline_runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "apps/pipeline/depth_prefetcher.h"
#include "apps/pipeline/initial_pose.h"
#include "apps/pipeline/output_set.h"
#include "apps/pipeline/slam_outputs.h"
#include "apps/pipeline/slam_pipeline.h"
#include "backend/keyframe_graph_batch.h"
#include "sensors/atomic_file.h"
#include "sensors/geometry.h"
#include "sensors/io/rosbag/rosbag_export.h"
#include "sensors/io/tum_io.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

class Progress {
 public:
  Progress(bool enabled, std::string label, double run_duration)
      : enabled_(enabled),
        label_(std::move(label)),
        duration_(run_duration),
        start_(std::chrono::steady_clock::now()) {}
  void Update(double run_time, size_t frames, bool force = false) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double rtf = wall > 0 ? run_time / wall : 0.0;
    const double eta = rtf > 0 ? (duration_ - run_time) / rtf : 0.0;
    std::fprintf(stderr, "\r%s: %5.1f%%  %zu frames  %.1fx real time  ETA %.0f s   ",
                 label_.c_str(), duration_ > 0 ? 100.0 * run_time / duration_ : 100.0, frames, rtf,
                 std::max(0.0, eta));
  }
  void Done() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  std::string label_;
  double duration_;
  std::chrono::steady_clock::time_point start_, last_;
};

// The config file, the --set overrides and the command-line switches, and the initial pose from
// the ground truth at the first depth frame when asked.
PipelineConfig LoadConfig(const OfflineOptions& options, const RunReader& run) {
  PipelineConfig config;
  if (!options.config_path.empty()) LoadPipelineConfig(options.config_path, &config);
  for (const std::string& kv : options.overrides) ApplyPipelineOverride(kv, &config);
  if (!options.mode.empty()) config.mode = backend::ParseEstimatorMode(options.mode);
  if (options.final_batch) config.final_batch = true;
  if (!options.build_map) config.build_map = false;
  if (config.initial_pose_from_groundtruth && !config.estimator.has_initial_pose) {
    const double t = run.depth().empty() ? run.StartStamp() : run.depth().front().stamp;
    if (const auto T0 = InitialPoseFromGroundTruth(run.groundtruth(), run.config(), t)) {
      config.estimator.has_initial_pose = true;
      config.estimator.T_world_base_initial = *T0;
    }
  }
  return config;
}

// Every event of the run through the pipeline in stamp order, the depth frames prepared ahead by
// options.threads workers when threads >= 2; fills the I/O stage times and each frame's time.
void ReplayRun(const OfflineOptions& options, const RunReader& run, SlamPipeline* pipeline,
               StageTimes* io_times, std::vector<double>* frame_ms) {
  std::unique_ptr<DepthPrefetcher> prefetcher;
  if (options.threads >= 2) {
    // As many decode workers as threads: with the main thread that is one more thread than
    // cores, so no core idles whichever side is the slower one.
    prefetcher = std::make_unique<DepthPrefetcher>(
        run,
        [pipeline](const DepthFrame& f, StageTimes* t) { return pipeline->PrepareFrame(f, t); },
        options.threads);
    pipeline->RunKeyframesOnThreads();
  }
  const double t0 = run.StartStamp();
  Progress progress(options.progress, options.progress_label, run.EndStamp() - t0);
  size_t frames = 0;
  for (const RunEvent& e : run.events()) {
    if (options.stop && options.stop->load()) throw Interrupted();
    switch (e.type) {
      case EventType::kEncoder:
        pipeline->OnEncoder(run.encoders()[e.index]);
        break;
      case EventType::kOdometryPose:
        pipeline->OnOdometryPose(run.odometry_poses()[e.index]);
        break;
      case EventType::kDepth: {
        ScopedStage whole(nullptr, "");
        if (prefetcher) {
          DepthPrefetcher::Item item = prefetcher->Next(e.index);
          pipeline->OnDepth(std::move(item.frame), std::move(item.prepared));
        } else {
          DepthFrame f;
          {
            ScopedStage s(io_times, "load_depth");
            f = run.LoadDepthFrame(e.index);
          }
          pipeline->OnDepth(std::move(f));
        }
        frame_ms->push_back(whole.ElapsedMs());
        ++frames;
        break;
      }
      case EventType::kColor: {
        const size_t index = e.index;
        pipeline->OnColorLazy(e.stamp, [&run, index] { return run.LoadColor(index); });
        break;
      }
    }
    progress.Update(e.stamp - t0, frames);
  }
  pipeline->Finish();
  if (prefetcher) {
    *io_times = prefetcher->times();  // its load_depth and cloud, and the pipeline's wait for it
    prefetcher.reset();
  }
  progress.Update(run.EndStamp() - t0, frames, true);
  progress.Done();
}

// --final-batch: every keyframe re-optimized in one batch, the map rebuilt from those poses. With
// loop closing the global keyframe graph (closures, odometry faults) was that batch, in Finish().
json FinalBatch(SlamPipeline* pipeline) {
  if (const LoopClosing* loop = pipeline->loop_closing()) {
    const backend::EstimatorStats stats = loop->GraphStats();
    return {{"by", "global_graph"},
            {"solve_ms", loop->last_solve().solve_ms},
            {"final_cost", loop->last_solve().final_cost},
            {"factors", stats.factors},
            {"rejections", stats.rejections}};
  }
  ScopedStage s(nullptr, "");
  const backend::BatchResult br = backend::OptimizeKeyframeGraph(
      pipeline->measurements(), pipeline->estimator().Poses(), pipeline->estimator_options());
  pipeline->ReplaceKeyframePoses(br.T_world_base);
  return {{"by", "keyframe_graph_batch"},
          {"solve_ms", s.ElapsedMs()},
          {"final_cost", br.final_cost},
          {"factors", br.stats.factors},
          {"rejections", br.stats.rejections}};
}

}  // namespace

OfflineResult RunOffline(const OfflineOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  // Fail early (before any work) when the output folder cannot be written.
  EnsureDirectory(options.out_dir);
  const RunReader run = RunReader::Open(options.run_dir, options.open);
  const PipelineConfig config = LoadConfig(options, run);
  SlamPipeline pipeline(run.config(), run.landmarks(), config);
  StageTimes io_times;
  std::vector<double> frame_ms;
  ReplayRun(options, run, &pipeline, &io_times, &frame_ms);
  const json batch_report = config.final_batch ? FinalBatch(&pipeline) : json(nullptr);

  OfflineResult result;
  result.trajectory = pipeline.FrameTrajectory();
  result.groundtruth = run.groundtruth();
  ReportInputs in;
  in.run = options.run_dir;
  in.duration_s = run.EndStamp() - run.StartStamp();
  in.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  in.frame_ms = frame_ms;
  in.extra_times = &io_times;
  in.groundtruth = &run.groundtruth();
  in.batch = batch_report;
  result.report = BuildReport(pipeline, pipeline.voxel_map(), in);
  const EncoderTickStats& ticks = run.encoder_ticks();
  result.report["encoder_ticks"] = {{"accepted", ticks.accepted},
                                    {"wraps", ticks.wraps},
                                    {"rejected_jumps", ticks.tick_jumps},
                                    {"resyncs", ticks.resyncs}};
  OutputOptions oo;
  oo.write_map_files = options.write_map_files;
  oo.write_pngs = options.write_pngs;
  oo.stop = options.stop;
  oo.threads = options.threads;
  oo.duration_s = in.duration_s;
  oo.started = wall_start;
  result.report = WriteSlamOutputs(options.out_dir, pipeline, pipeline.voxel_map(),
                                   run.groundtruth(), result.report, oo);
  if (!options.rosbag_out.empty()) WriteRosbagExport(options.rosbag_out, RosbagExportOf(pipeline));
  return result;
}

}  // namespace tofslam::pipeline
