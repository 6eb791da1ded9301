// PrepareSuite: turns datasets/benchmark.yaml into run directories (simulated or imported once,
// cached in runs_dir with the command that made them, regenerated when it changes).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "apps/eval/benchmark.h"
#include "apps/eval/child_process.h"
#include "sensors/atomic_file.h"
#include "sensors/input_error.h"
#include "sensors/io/import_7scenes.h"
#include "sensors/yaml_fields.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;

namespace {

// Runs `make(tmp_dir)` into a temporary folder and moves it into place, unless `dir` already
// holds a run made by the same recipe.
bool EnsureRun(const std::string& dir, const std::string& recipe,
               const std::function<bool(const std::string&)>& make) {
  const std::string stamp = (fs::path(dir) / ".recipe").string();
  if (fs::exists(fs::path(dir) / "depth.txt") && ReadFileText(stamp) == recipe) return true;
  const std::string tmp = dir + ".partial";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(fs::path(dir).parent_path(), ec);
  if (!make(tmp)) {
    fs::remove_all(tmp, ec);
    return false;
  }
  WriteFileAtomic((fs::path(tmp) / ".recipe").string(), recipe);
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir, ec);
  return !ec;
}

}  // namespace

std::vector<BenchmarkRun> PrepareSuite(const std::string& suite_path, const std::string& runs_dir,
                                       const std::string& bin_dir) {
  const fs::path root = fs::absolute(suite_path).parent_path().parent_path();
  auto resolve = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (root / p).lexically_normal().string();
  };
  YAML::Node doc = LoadYamlFile(suite_path);
  YamlObject top(doc, suite_path);
  top.MarkUsed("runs");
  top.Finish();
  const YAML::Node list = doc["runs"];
  if (!list || !list.IsSequence()) throw InputError(suite_path, 1, "runs: expected a list");
  std::vector<BenchmarkRun> out;
  int index = 0;
  for (const YAML::Node& n : list) {
    YamlObject e(n, suite_path, "runs[" + std::to_string(index++) + "]");
    BenchmarkRun br;
    std::string scenario, import7, run, mrclam, config;
    int seed = 1;
    std::vector<std::string> args;
    e.Get("name", &br.name);
    if (br.name.empty()) e.Fail("name", "missing key");
    e.Get("scenario", &scenario);
    e.Get("seed", &seed);
    e.Get("import_7scenes", &import7);
    e.Get("run", &run);
    e.Get("mrclam", &mrclam);
    e.Get("robot", &br.mrclam_robot);
    e.Get("config", &config);
    if (!config.empty()) {
      br.config_path = resolve(config);
      if (!fs::exists(br.config_path)) e.Fail("config", br.config_path + " does not exist");
    }
    if (e.Has("args")) {
      for (const YAML::Node& a : n["args"]) args.push_back(a.as<std::string>());
    }
    e.MarkUsed("args");
    if (e.Has("modes")) {
      for (const YAML::Node& m : n["modes"]) br.modes.push_back(m.as<std::string>());
    }
    e.MarkUsed("modes");
    e.Finish();
    const std::string dir = (fs::path(runs_dir) / br.name).string();
    if (!scenario.empty()) {
      std::vector<std::string> argv = {bin_dir + "/tofslam_simulate", "--scenario", scenario,
                                       "--seed", std::to_string(seed)};
      argv.insert(argv.end(), args.begin(), args.end());
      const std::string cmd = JoinArgv(argv);
      const bool ok = EnsureRun(dir, cmd, [&](const std::string& tmp) {
        std::fprintf(stderr, "slam_benchmark: simulating %s\n", br.name.c_str());
        std::vector<std::string> with_out = argv;
        with_out.insert(with_out.end(), {"--out", tmp});
        return RunChild(with_out, "", "") == 0;
      });
      if (!ok) throw std::runtime_error("simulating " + br.name + " failed: " + cmd);
      br.dir = dir;
    } else if (!import7.empty()) {
      const std::string src = resolve(import7);
      if (!fs::exists(src)) {
        std::fprintf(stderr, "slam_benchmark: skipping %s (%s is absent)\n", br.name.c_str(),
                     src.c_str());
        continue;
      }
      const bool ok = EnsureRun(dir, "import_7scenes " + src, [&](const std::string& tmp) {
        std::fprintf(stderr, "slam_benchmark: importing %s\n", br.name.c_str());
        return Import7Scenes(src, tmp) > 0;
      });
      if (!ok) throw std::runtime_error("importing " + src + " failed");
      br.dir = dir;
    } else if (!run.empty()) {
      br.dir = resolve(run);
    } else if (!mrclam.empty()) {
      br.mrclam_dir = resolve(mrclam);
      if (!fs::exists(br.mrclam_dir)) {
        std::fprintf(stderr, "slam_benchmark: skipping %s (%s is absent)\n", br.name.c_str(),
                     br.mrclam_dir.c_str());
        continue;
      }
    } else {
      throw InputError(suite_path, n.Mark().line + 1,
                       "entry " + br.name + " needs scenario, import_7scenes, run or mrclam");
    }
    out.push_back(std::move(br));
  }
  return out;
}

}  // namespace tofslam::pipeline
