// Fresh temporary folders for tests, removed when the test process ends; kept (and named on
// stderr) when a test of the process failed, so that its files can be looked at.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace tofslam::testing {

// The folders made by MakeTempDir in this process. Its destructor runs at exit, before gtest's
// UnitTest (constructed earlier) is destroyed, so the verdict is still there to ask.
class TempDirRegistry {
 public:
  static TempDirRegistry& Get() {
    static TempDirRegistry registry;
    return registry;
  }
  void Add(std::string dir) {
    std::lock_guard<std::mutex> lock(mutex_);
    dirs_.push_back(std::move(dir));
  }
  ~TempDirRegistry() {
    const bool failed = ::testing::UnitTest::GetInstance()->Failed();
    for (const std::string& dir : dirs_) {
      if (failed) {
        std::fprintf(stderr, "kept for inspection: %s\n", dir.c_str());
        continue;
      }
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  }

 private:
  TempDirRegistry() = default;
  std::mutex mutex_;
  std::vector<std::string> dirs_;
};

// A new folder under the system's temporary directory, "tofslam-TAG-XXXXXX": unique per call, so
// tests that ctest runs side by side never share one.
inline std::string MakeTempDir(const std::string& tag) {
  std::string templ =
      (std::filesystem::temp_directory_path() / ("tofslam-" + tag + "-XXXXXX")).string();
  if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed: " + templ);
  TempDirRegistry::Get().Add(templ);
  return templ;
}

}  // namespace tofslam::testing
