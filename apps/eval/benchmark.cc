#include "apps/eval/benchmark.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/eval/child_process.h"
#include "apps/eval/plot_png.h"
#include "apps/eval/trajectory_metrics.h"
#include "sensors/atomic_file.h"
#include "sensors/io/run_reader.h"
#include "sensors/io/tum_io.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::vector<std::string> SplitCommaList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

namespace {

std::string SelfDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

double Get(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

std::string Fmt(double v, const char* f = "%.3f") {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

struct Cell {
  std::string run, mode;
  bool ok = false;
  std::string error;
  json report;
  std::vector<StampedPose> trajectory;
};

// The runs named on the command line ("DIR" or "name=DIR") and those of the suite.
std::vector<BenchmarkRun> CollectRuns(const BenchmarkOptions& options) {
  std::vector<BenchmarkRun> runs;
  for (const std::string& r : options.runs) {
    BenchmarkRun br;
    const size_t eq = r.find('=');
    br.name = eq != std::string::npos ? r.substr(0, eq) : fs::path(r).filename().string();
    br.dir = eq != std::string::npos ? r.substr(eq + 1) : r;
    runs.push_back(br);
  }
  if (!options.suite_path.empty()) {
    for (BenchmarkRun& br : PrepareSuite(options.suite_path, options.runs_dir, SelfDir())) {
      runs.push_back(std::move(br));
    }
  }
  return runs;
}

// MR.CLAM (planar range-bearing robot): the backend's own benchmark app, one cell per mode read
// from its report.json. Returns false when it failed.
bool RunMrclamCells(const BenchmarkRun& br, const BenchmarkOptions& options,
                    std::vector<Cell>* cells) {
  const std::string out = (fs::path(options.out_dir) / br.name).string();
  EnsureDirectory(out);
  const int rc = RunChild({SelfDir() + "/mrclam_benchmark", br.mrclam_dir, "--robot",
                           std::to_string(br.mrclam_robot), "--out", out},
                          out + "/stdout.txt", out + "/stderr.txt");
  const json report = json::parse(ReadFileText(out + "/report.json"), nullptr, false);
  if (rc != 0 || report.is_discarded() || !report.contains("modes")) {
    std::fprintf(stderr, "slam_benchmark: %s failed (exit %d, see %s/stderr.txt)\n",
                 br.name.c_str(), rc, out.c_str());
    return false;
  }
  for (const auto& [mode, figures] : report["modes"].items()) {
    Cell c;
    c.run = br.name;
    c.mode = mode;
    c.ok = true;
    c.report = figures;
    c.trajectory = ReadTumFile(out + "/" + mode + ".tum");
    cells->push_back(std::move(c));
  }
  return true;
}

// One slam_offline process for one run and mode (its own time and peak memory).
Cell RunOfflineCell(const BenchmarkRun& br, const std::string& mode,
                    const std::string& slam_offline, const BenchmarkOptions& options) {
  Cell c;
  c.run = br.name;
  c.mode = mode;
  const std::string out = (fs::path(options.out_dir) / br.name / mode).string();
  EnsureDirectory(out);
  std::vector<std::string> argv = {slam_offline, br.dir, "--mode",       mode,
                                   "--out",      out,    "--no-progress"};
  if (!options.with_map) argv.push_back("--no-map");
  const std::string& config = br.config_path.empty() ? options.config_path : br.config_path;
  if (!config.empty()) argv.insert(argv.end(), {"--config", config});
  const int rc = RunChild(argv, out + "/stdout.txt", out + "/stderr.txt");
  if (rc != 0) {
    c.error = ReadFileText(out + "/stderr.txt");
    std::fprintf(stderr, "slam_benchmark: %s %s failed (exit %d): %s\n", br.name.c_str(),
                 mode.c_str(), rc, c.error.c_str());
    return c;
  }
  c.report = json::parse(ReadFileText(out + "/report.json"), nullptr, false);
  c.ok = !c.report.is_discarded();
  if (c.ok) c.trajectory = ReadTumFile(out + "/trajectory.tum");
  return c;
}

// One cell's row of results.md and results.csv; returns its measurements_digest.
std::string AppendRow(const Cell& c, std::ostream* md, std::ostream* csv) {
  if (!c.ok) {
    *md << "| " << c.run << " | " << c.mode << " | failed | | | | | | | | | | |\n";
    *csv << c.run << "," << c.mode << ",,,,,,,,,,,,,,\n";
    return "";
  }
  const json& r = c.report;
  int64_t lm_rej = 0;
  if (r.contains("rejections")) {
    for (const auto& [key, v] : r["rejections"].items()) {
      if (key.find("landmark") != std::string::npos && v.is_number()) lm_rej += v.get<int64_t>();
    }
  }
  const std::string digest = r.value("measurements_digest", std::string());
  // Loop closures accepted by verification, and how many of them the ground truth calls false
  // (relative pose > 10 cm or > 3 deg off); "-" without loop closing.
  std::string loops = "-", loops_acc, loops_false;
  if (r.contains("loop_closure") && r["loop_closure"].is_object()) {
    const json& l = r["loop_closure"];
    loops_acc = std::to_string(l.value("accepted", 0));
    loops_false = l.contains("false_accepted") ? std::to_string(l.value("false_accepted", 0)) : "";
    loops = loops_acc + " / " + (loops_false.empty() ? "?" : loops_false);
  }
  *md << "| " << c.run << " | " << c.mode << " | " << Fmt(Get(r, "ate_rmse_m"), "%.4f") << " | "
      << Fmt(Get(r, "ate_max_m")) << " | " << Fmt(Get(r, "rpe_trans_m_per_m"), "%.4f") << " | "
      << Fmt(Get(r, "rpe_rot_deg_per_m")) << " | " << Fmt(Get(r, "rpe_trans_rmse_m"), "%.4f")
      << " | " << Fmt(Get(r, "frame_ms_median"), "%.2f") << " | "
      << Fmt(Get(r, "frame_ms_p95"), "%.2f") << " | " << Fmt(Get(r, "solve_ms_median"), "%.2f")
      << " | " << Fmt(Get(r, "peak_rss_mb"), "%.0f") << " | " << lm_rej << " | " << loops << " |\n";
  *csv << c.run << "," << c.mode << "," << Fmt(Get(r, "ate_rmse_m"), "%.6f") << ","
       << Fmt(Get(r, "ate_max_m"), "%.6f") << "," << Fmt(Get(r, "rpe_trans_m_per_m"), "%.6f") << ","
       << Fmt(Get(r, "rpe_rot_deg_per_m"), "%.6f") << "," << Fmt(Get(r, "rpe_trans_rmse_m"), "%.6f")
       << "," << Fmt(Get(r, "frame_ms_median"), "%.4f") << ","
       << Fmt(Get(r, "frame_ms_p95"), "%.4f") << "," << Fmt(Get(r, "solve_ms_median"), "%.4f")
       << "," << Fmt(Get(r, "peak_rss_mb"), "%.1f") << "," << r.value("keyframes", 0) << ","
       << lm_rej << "," << digest << "," << loops_acc << "," << loops_false << "\n";
  return digest;
}

// results.md and results.csv; returns the Markdown.
std::string WriteTables(const std::vector<Cell>& cells, const BenchmarkOptions& options) {
  std::ostringstream md, csv;
  md << "# tofslam benchmark\n\n"
     << "Every mode runs the same frontend and noise models on the same run. Whether `kf` and "
        "`window` received identical keyframe measurements is checked below (the "
        "`measurements_digest` of each report.json).\n\n"
     << "| run | mode | ATE RMSE (m) | max error (m) | RPE (m/m) | RPE (deg/m) | RPE 1 s (m) | "
        "frame ms median | frame ms p95 | solve ms median | peak MB | landmark rejections | "
        "loops accepted / false |\n"
     << "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: "
        "|\n";
  csv << "run,mode,ate_rmse_m,ate_max_m,rpe_trans_m_per_m,rpe_rot_deg_per_m,rpe_trans_rmse_m,"
         "frame_ms_median,frame_ms_p95,solve_ms_median,peak_rss_mb,keyframes,"
         "landmark_rejections,measurements_digest,loops_accepted,loops_false\n";
  std::map<std::string, std::map<std::string, std::string>> digests;
  for (const Cell& c : cells) {
    const std::string digest = AppendRow(c, &md, &csv);
    if (c.ok) digests[c.run][c.mode] = digest;
  }
  md << "\n";
  for (const auto& [run, by_mode] : digests) {
    if (by_mode.count("kf") && by_mode.count("window") && !by_mode.at("kf").empty()) {
      md << "- " << run << ": kf and window measurements "
         << (by_mode.at("kf") == by_mode.at("window") ? "identical" : "DIFFER") << "\n";
    }
  }
  if (!options.config_path.empty()) md << "\nConfiguration: `" << options.config_path << "`\n";
  if (!cells.empty() && cells.front().ok && cells.front().report.contains("config")) {
    md << "\nPipeline configuration used (defaults unless a config file is named):\n\n```json\n"
       << cells.front().report["config"].dump(2) << "\n```\n";
  }
  WriteFileAtomic((fs::path(options.out_dir) / "results.md").string(), md.str());
  WriteFileAtomic((fs::path(options.out_dir) / "results.csv").string(), csv.str());
  return md.str();
}

// One run's trajectories (aligned to the ground truth when there is one) and error over time;
// its ATE per mode goes to (*bars)[mode].y[g].
void PlotRun(const BenchmarkRun& run, size_t g, const std::vector<Cell>& cells,
             const BenchmarkOptions& options, std::vector<plot::Series>* bars) {
  const std::string& name = run.name;
  const std::string& dir = run.dir;
  std::vector<StampedPose> gt;
  if (dir.empty()) {
    for (size_t m = 0; m < options.modes.size(); ++m) {
      for (const Cell& c : cells) {
        if (c.run == name && c.mode == options.modes[m])
          (*bars)[m].y[g] = Get(c.report, "ate_rmse_m");
      }
    }
    return;
  }
  try {
    RunOpenOptions ro;
    ro.check_images_exist = false;
    gt = RunReader::Open(dir, ro).groundtruth();
  } catch (const std::exception&) {
  }
  std::vector<plot::Series> top, err;
  if (!gt.empty()) {
    plot::Series s;
    s.name = "ground truth";
    s.rgb = {0, 0, 0};
    for (const StampedPose& p : gt) {
      s.x.push_back(p.pose.translation().x());
      s.y.push_back(p.pose.translation().y());
    }
    top.push_back(s);
  }
  for (size_t m = 0; m < options.modes.size(); ++m) {
    for (const Cell& c : cells) {
      if (c.run != name || c.mode != options.modes[m] || !c.ok) continue;
      (*bars)[m].y[g] = Get(c.report, "ate_rmse_m");
      plot::Series s;
      s.name = c.mode;
      s.rgb = plot::PaletteColor(m + 1);
      if (!gt.empty()) {
        const eval::TrajectoryErrors e = eval::EvaluateTrajectory(gt, c.trajectory, {});
        for (const StampedPose& p : e.aligned_estimate) {
          s.x.push_back(p.pose.translation().x());
          s.y.push_back(p.pose.translation().y());
        }
        plot::Series es;
        es.name = c.mode;
        es.rgb = s.rgb;
        for (size_t i = 0; i < e.stamps.size(); ++i) {
          es.x.push_back(e.stamps[i] - e.stamps.front());
          es.y.push_back(e.ate_errors_m[i]);
        }
        err.push_back(es);
      } else {
        for (const StampedPose& p : c.trajectory) {
          s.x.push_back(p.pose.translation().x());
          s.y.push_back(p.pose.translation().y());
        }
      }
      top.push_back(s);
    }
  }
  const fs::path dirp = fs::path(options.out_dir) / name;
  EnsureDirectory(dirp.string());
  if (!top.empty()) {
    plot::LinePlotPng((dirp / "trajectories.png").string(), name + ": trajectories (aligned)",
                      "x (m)", "y (m)", top, true);
  }
  if (!err.empty()) {
    plot::LinePlotPng((dirp / "error_over_time.png").string(), name + ": position error",
                      "time (s)", "error after alignment (m)", err, false);
  }
}

// Per run, top-down trajectories of every mode against the ground truth and the error over time;
// for all runs, a bar chart of ATE per mode.
void WritePlots(const std::vector<BenchmarkRun>& runs, const std::vector<Cell>& cells,
                const BenchmarkOptions& options) {
  std::vector<plot::Series> bars;
  std::vector<std::string> groups;
  for (const BenchmarkRun& r : runs) groups.push_back(r.name);
  for (size_t m = 0; m < options.modes.size(); ++m) {
    plot::Series s;
    s.name = options.modes[m];
    s.rgb = plot::PaletteColor(m + 1);
    s.y.assign(groups.size(), NAN);
    s.x.assign(groups.size(), 0.0);
    bars.push_back(s);
  }
  for (size_t g = 0; g < runs.size(); ++g) PlotRun(runs[g], g, cells, options, &bars);
  plot::BarChartPng((fs::path(options.out_dir) / "ate_per_mode.png").string(), "ATE RMSE per mode",
                    "ATE RMSE (m)", groups, bars);
}

}  // namespace

int RunBenchmark(const BenchmarkOptions& options) {
  EnsureDirectory(options.out_dir);
  const std::string slam_offline =
      options.slam_offline.empty() ? SelfDir() + "/slam_offline" : options.slam_offline;
  if (!fs::exists(slam_offline)) throw std::runtime_error(slam_offline + ": not found");
  const std::vector<BenchmarkRun> runs = CollectRuns(options);
  size_t total = 0;
  for (const BenchmarkRun& br : runs)
    total += br.modes.empty() ? options.modes.size() : br.modes.size();

  std::vector<Cell> cells;
  int failures = 0;
  size_t k = 0;
  for (const BenchmarkRun& br : runs) {
    if (!br.mrclam_dir.empty()) {
      std::fprintf(stderr, "slam_benchmark: [%zu/%zu] %s (mrclam_benchmark)\n", ++k, total,
                   br.name.c_str());
      if (!RunMrclamCells(br, options, &cells)) ++failures;
      continue;
    }
    for (const std::string& mode : br.modes.empty() ? options.modes : br.modes) {
      std::fprintf(stderr, "slam_benchmark: [%zu/%zu] %s %s\n", ++k, total, br.name.c_str(),
                   mode.c_str());
      cells.push_back(RunOfflineCell(br, mode, slam_offline, options));
      if (!cells.back().ok) ++failures;
    }
  }
  const std::string md = WriteTables(cells, options);
  WritePlots(runs, cells, options);
  std::cout << md;
  std::fprintf(stderr, "slam_benchmark: wrote %s/results.md, results.csv and plots\n",
               options.out_dir.c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace tofslam::pipeline
