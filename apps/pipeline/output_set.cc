#include "apps/pipeline/output_set.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <set>

#include "sensors/atomic_file.h"

namespace tofslam::pipeline {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kStagingPrefix = ".tofslam-staging-";
constexpr const char* kReport = "report.json";
// Files any earlier tofslam output set may hold (older sets did not list their files).
const char* const kKnownOutputs[] = {"trajectory.tum", "keyframes.tum",   "map.bt",
                                     "map.ot",         "map.ply",         "map_top.png",
                                     "map_side.png",   "live_stats.json", "map_grid.pgm",
                                     "map_grid.yaml",  "map_grid.png"};

bool ProcessAlive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

// The PID in ".tofslam-staging-PID" or ".name.tmp-PID.ext", or 0.
long PidOf(const std::string& name) {
  size_t at = std::string::npos;
  if (name.rfind(kStagingPrefix, 0) == 0) {
    at = std::string(kStagingPrefix).size();
  } else if (name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos) {
    at = name.find(".tmp-") + 5;
  }
  if (at == std::string::npos) return 0;
  try {
    return std::stol(name.substr(at));
  } catch (const std::exception&) {
    return 0;
  }
}

// Removes staging folders and temporary files left by processes that no longer run (SIGKILL).
void RemoveOrphans(const std::string& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const long pid = PidOf(e.path().filename().string());
    if (pid > 0 && pid != ::getpid() && !ProcessAlive(pid)) fs::remove_all(e.path(), ec);
  }
}

// The files the set currently in `dir` lists, plus the names older sets used.
std::set<std::string> PreviousOutputs(const std::string& dir) {
  std::set<std::string> names(std::begin(kKnownOutputs), std::end(kKnownOutputs));
  std::ifstream in((fs::path(dir) / kReport).string());
  const json old = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (old.is_object() && old.contains("output_files") && old["output_files"].is_array()) {
    for (const json& n : old["output_files"]) {
      // Only plain names: a crafted report.json must not make us delete elsewhere.
      if (n.is_string() && fs::path(n.get<std::string>()).filename() == n.get<std::string>()) {
        names.insert(n.get<std::string>());
      }
    }
  }
  return names;
}

}  // namespace

OutputSet::OutputSet(std::string out_dir, const std::atomic<bool>* stop)
    : out_dir_(std::move(out_dir)), stop_(stop) {
  EnsureDirectory(out_dir_);
  RemoveOrphans(out_dir_);
  staging_ = (fs::path(out_dir_) / (kStagingPrefix + std::to_string(::getpid()))).string();
  std::error_code ec;
  fs::remove_all(staging_, ec);
  EnsureDirectory(staging_);
}

OutputSet::~OutputSet() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string OutputSet::Path(const std::string& name) {
  if (stop_ && stop_->load()) throw Interrupted();
  names_.push_back(name);
  return (fs::path(staging_) / name).string();
}

nlohmann::json OutputSet::Commit(json report) {
  if (stop_ && stop_->load()) throw Interrupted();
  const fs::path out(out_dir_);
  for (const std::string& name : names_) {
    if (fs::is_directory(out / name)) {
      throw std::runtime_error((out / name).string() +
                               ": is a directory, cannot write the output there");
    }
  }
  std::error_code ec;
  const std::set<std::string> previous = PreviousOutputs(out_dir_);  // read before it goes
  // From here on the set in OUT is incomplete until report.json is back.
  fs::remove(out / kReport, ec);
  const std::set<std::string> fresh(names_.begin(), names_.end());
  for (const std::string& old : previous) {
    if (!fresh.count(old) && fs::is_regular_file(out / old)) fs::remove(out / old, ec);
  }
  for (const std::string& name : names_) {
    fs::rename(fs::path(staging_) / name, out / name, ec);
    if (ec)
      throw std::runtime_error((out / name).string() +
                               ": cannot move the output into place: " + ec.message());
  }
  std::vector<std::string> files = names_;
  files.push_back(kReport);
  report["output_files"] = files;
  WriteFileAtomic((out / kReport).string(), report.dump(2) + "\n");
  return report;
}

void InvalidateOutputSet(const std::string& out_dir) {
  std::error_code ec;
  fs::remove(fs::path(out_dir) / kReport, ec);
}

}  // namespace tofslam::pipeline
