// A run directory is written whole or not at all: the writer fills "DST.partial-PID" beside DST
// and Commit() renames it into place. Anything that stops the writer first (an error, SIGINT,
// SIGKILL) leaves DST as it was; a later StagingDir for the same DST removes the partial folders
// of processes that are gone.
#pragma once

#include <string>

namespace tofslam {

class StagingDir {
 public:
  enum class Existing {
    kRefuse,      // DST must not exist or be an empty folder (importers)
    kReplaceRun,  // DST may also be an earlier run directory (has run.yaml), replaced on Commit
  };
  // Throws std::runtime_error naming DST when it exists and may not be replaced.
  StagingDir(const std::string& dst, Existing existing);
  ~StagingDir();  // removes the staging folder unless committed
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const std::string& path() const { return path_; }
  void Commit();  // moves the staging folder to DST (an earlier run there is removed)

 private:
  std::string dst_, path_;
  bool committed_ = false;
};

}  // namespace tofslam
