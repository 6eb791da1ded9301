// g2o reading/writing and batch pose-graph optimization: a written graph reads back identically,
// bad lines name file:line, and on the tiny 3D grid both initializations reach the same optimum
// of F, which the chi2 solution does not beat under F.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "backend/pose_graph.h"
#include "backend/pose_graph_optimizer.h"
#include "sensors/input_error.h"

namespace tofslam::backend {
namespace {

const std::string kDir = std::string(TOFSLAM_SHARED_DATA) + "/pose_graph_benchmarks_g2o";

TEST(PoseGraph, OptimizesTinyGridAndRoundTrips) {
  const std::string in = kDir + "/tinyGrid3D.g2o";
  if (!std::ifstream(in)) GTEST_SKIP() << "no " << in;
  const PoseGraph g = ReadG2o(in);
  EXPECT_EQ(g.dimension, 3);
  EXPECT_EQ(g.vertices.size(), 9u);
  EXPECT_EQ(g.edges.size(), 11u);
  PoseGraphOptions o;
  const PoseGraphResult chordal = OptimizePoseGraph(g, o);
  o.init = "file";
  const PoseGraphResult from_file = OptimizePoseGraph(g, o);
  o.cost = "chi2";
  const PoseGraphResult chi2 = OptimizePoseGraph(g, o);
  EXPECT_LT(chordal.F, chordal.initial_F);
  EXPECT_NEAR(chordal.F, from_file.F, 1e-6 * chordal.F);
  EXPECT_GE(chi2.F, chordal.F * (1 - 1e-9));
  EXPECT_LE(chi2.chi2, chordal.chi2 * (1 + 1e-4));  // chi2 is minimized with 2 vec(q) ≈ log map
  const std::string out = ::testing::TempDir() + "/tiny_out.g2o";
  WriteG2o(out, g, chordal.poses);
  const PoseGraph back = ReadG2o(out);
  ASSERT_EQ(back.vertices.size(), g.vertices.size());
  EXPECT_NEAR(ChordalObjective(back, back.vertices), chordal.F, 1e-6 * chordal.F);
}

TEST(PoseGraph, Se2ChainWithoutVerticesAndErrors) {
  const std::string path = ::testing::TempDir() + "/chain.g2o";
  {
    std::ofstream f(path);
    f << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 1.5707963 1 0 0 1 0 1\nEDGE_SE2 0 2 2 0 1.5707963 1 0 0 1 0 1\n";
  }
  const PoseGraph g = ReadG2o(path);
  ASSERT_EQ(g.vertices.size(), 3u);
  EXPECT_NEAR(g.vertices.at(2).translation().x(), 2.0, 1e-9);
  const PoseGraphResult r = OptimizePoseGraph(g, {});
  EXPECT_LT(r.F, 1e-9);  // consistent edges: zero objective
  {
    std::ofstream f(path);
    f << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 x\n";
  }
  try {
    ReadG2o(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

}  // namespace
}  // namespace tofslam::backend
