// A chi-square gate that cannot lock an estimator out, shared by the sliding window and the
// Kalman filter: after `reopen_after` consecutive rejections of a kind the next finite observation
// is let through anyway (the caller inflates its covariance so that its chi2 equals the gate).
// Counts "<kind>_chi2", "<kind>_gate_reopened" and "<kind>_invalid" (non-finite chi2).
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>

namespace tofslam::backend {

enum class GateDecision { kAccept, kReopen, kReject };

class ReopeningGate {
 public:
  explicit ReopeningGate(int reopen_after) : reopen_after_(reopen_after) {}

  GateDecision Decide(double chi2, double gate_chi2, const std::string& kind,
                      std::map<std::string, int64_t>* rejections) {
    if (!std::isfinite(chi2)) {
      ++(*rejections)[kind + "_invalid"];
      return GateDecision::kReject;
    }
    int& run = runs_[kind];
    if (chi2 <= gate_chi2) {
      run = 0;
      return GateDecision::kAccept;
    }
    if (run >= reopen_after_) {
      run = 0;
      ++(*rejections)[kind + "_gate_reopened"];
      return GateDecision::kReopen;
    }
    ++run;
    ++(*rejections)[kind + "_chi2"];
    return GateDecision::kReject;
  }
  // The estimate was re-anchored: earlier rejections say nothing about it any more.
  void Reset() { runs_.clear(); }

 private:
  int reopen_after_;
  std::map<std::string, int> runs_;  // consecutive rejections per kind
};

}  // namespace tofslam::backend
