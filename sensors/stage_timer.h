// Per-stage wall-clock timings (milliseconds) with median and 95th percentile, for report.json.
#pragma once

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace tofslam {

class StageTimes {
 public:
  void Add(const std::string& stage, double ms) { samples_[stage].push_back(ms); }
  // Every sample of `other` added to this one's (stage times of several threads in one report).
  void AddAll(const StageTimes& other) {
    for (const auto& [stage, v] : other.samples_) {
      samples_[stage].insert(samples_[stage].end(), v.begin(), v.end());
    }
  }
  const std::map<std::string, std::vector<double>>& samples() const { return samples_; }
  static double Percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const double pos = p * (v.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    const double f = pos - i;
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
  }

 private:
  std::map<std::string, std::vector<double>> samples_;
};

// Adds the time from construction to destruction to a stage.
class ScopedStage {
 public:
  ScopedStage(StageTimes* times, std::string stage)
      : times_(times), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
  ~ScopedStage() {
    if (times_) times_->Add(stage_, ElapsedMs());
  }
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
        .count();
  }

 private:
  StageTimes* times_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace tofslam
