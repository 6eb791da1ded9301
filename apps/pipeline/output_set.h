// An all-or-nothing set of output files in one folder (issue 18 item 8). Every file of the set is
// written into a hidden staging folder inside OUT first; Commit() then removes OUT/report.json
// (the completion marker) and the files of the earlier set that the new one does not contain,
// renames the staged files into OUT and writes report.json last, with "output_files" listing
// the set. So a reader can tell: OUT holds a complete set exactly when report.json exists and
// every file it lists exists. A set destroyed without Commit() (an error, SIGINT) removes its
// staging folder and leaves OUT as it was; staging folders and temporaries of killed processes
// are removed by the next OutputSet on the same folder.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace tofslam::pipeline {

class OutputSet {
 public:
  // Creates out_dir and its staging folder; throws std::runtime_error naming the path if it cannot.
  explicit OutputSet(std::string out_dir, const std::atomic<bool>* stop = nullptr);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Where to write the set's file `name` (a plain file name) before Commit(). Throws
  // Interrupted when the stop flag is set (so a signal stops between two files).
  std::string Path(const std::string& name);
  // Moves every staged file into place, then writes report.json (+ "output_files"); returns
  // the report as written.
  nlohmann::json Commit(nlohmann::json report);
  const std::string& out_dir() const { return out_dir_; }

 private:
  std::string out_dir_, staging_;
  const std::atomic<bool>* stop_;
  std::vector<std::string> names_;
};

// Removes OUT/report.json so that files replaced during a run (live map snapshots) cannot pass
// for a complete earlier set.
void InvalidateOutputSet(const std::string& out_dir);

// Thrown when a stop flag (SIGINT / SIGTERM) ends a run before its outputs were committed.
struct Interrupted : std::runtime_error {
  Interrupted()
      : std::runtime_error("interrupted: no outputs written (the earlier set, if any, is intact)") {
  }
};

}  // namespace tofslam::pipeline
