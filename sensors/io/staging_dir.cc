#include "sensors/io/staging_dir.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <stdexcept>

namespace tofslam {

namespace fs = std::filesystem;

namespace {

// "DST.partial-PID" folders of processes that no longer exist (killed writers).
void RemoveOrphans(const fs::path& dst) {
  const std::string prefix = dst.filename().string() + ".partial-";
  std::error_code ec;
  const fs::path parent = dst.parent_path().empty() ? fs::path(".") : dst.parent_path();
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == 0 || errno != ESRCH) continue;
    fs::remove_all(e.path(), ec);
  }
}

// "out/run/" names the folder "out/run" (its staging folder goes beside it, not inside).
std::string WithoutTrailingSlash(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}

}  // namespace

StagingDir::StagingDir(const std::string& dst_path, Existing existing)
    : dst_(WithoutTrailingSlash(dst_path)) {
  const std::string& dst = dst_;
  std::error_code ec;
  const bool empty_dir = fs::is_directory(dst, ec) && fs::is_empty(dst, ec);
  const bool earlier_run = fs::is_directory(dst, ec) && fs::is_regular_file(dst + "/run.yaml", ec);
  if (fs::exists(dst, ec) && !empty_dir && !(existing == Existing::kReplaceRun && earlier_run)) {
    throw std::runtime_error(dst + (existing == Existing::kReplaceRun
                                        ? ": exists and is not a run directory (nothing written)"
                                        : ": exists and is not an empty folder (nothing written)"));
  }
  RemoveOrphans(fs::path(dst));
  path_ = dst + ".partial-" + std::to_string(::getpid());
  fs::remove_all(path_, ec);
}

StagingDir::~StagingDir() {
  std::error_code ec;
  if (!committed_) fs::remove_all(path_, ec);
}

void StagingDir::Commit() {
  std::error_code ec;
  const std::string old = dst_ + ".old-" + std::to_string(::getpid());
  if (fs::exists(dst_, ec)) fs::rename(dst_, old);  // the earlier run or an empty folder
  fs::rename(path_, dst_);
  committed_ = true;
  fs::remove_all(old, ec);
}

}  // namespace tofslam
