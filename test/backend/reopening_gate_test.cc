// The reopening chi-square gate the window and the Kalman filter share.
#include "backend/reopening_gate.h"

#include <gtest/gtest.h>

#include <limits>

namespace tofslam::backend {
namespace {

TEST(ReopeningGate, RejectsThenReopensAfterTheConfiguredRun) {
  ReopeningGate gate(2);
  std::map<std::string, int64_t> counts;
  EXPECT_EQ(gate.Decide(1.0, 5.0, "tag", &counts), GateDecision::kAccept);
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReject);
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReject);
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReopen);
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReject);  // a new run
  EXPECT_EQ(counts["tag_chi2"], 3);
  EXPECT_EQ(counts["tag_gate_reopened"], 1);
  // Kinds count separately; an accepted observation ends the run.
  EXPECT_EQ(gate.Decide(9.0, 5.0, "range", &counts), GateDecision::kReject);
  EXPECT_EQ(gate.Decide(1.0, 5.0, "tag", &counts), GateDecision::kAccept);
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReject);
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReject);
  gate.Reset();
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReject);
  EXPECT_EQ(counts["range_chi2"], 1);
}

TEST(ReopeningGate, NonFiniteChi2IsInvalidAndNeverReopens) {
  ReopeningGate gate(0);
  std::map<std::string, int64_t> counts;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(gate.Decide(nan, 5.0, "tag", &counts), GateDecision::kReject);
  EXPECT_EQ(gate.Decide(std::numeric_limits<double>::infinity(), 5.0, "tag", &counts),
            GateDecision::kReject);
  EXPECT_EQ(counts["tag_invalid"], 2);
  EXPECT_EQ(gate.Decide(9.0, 5.0, "tag", &counts), GateDecision::kReopen);  // reopen_after 0
}

}  // namespace
}  // namespace tofslam::backend
