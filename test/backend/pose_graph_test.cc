// g2o reading/writing and batch pose-graph optimization: a written graph reads back identically,
// bad lines name file:line, and on the tiny 3D grid both initializations reach the same optimum
// of F, which the chi2 solution does not beat under F.
#include "backend/pose_graph.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "backend/pose_graph_optimizer.h"
#include "sensors/input_error.h"
#include "test/temp_dir.h"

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
  o.init = PoseGraphInit::kFile;
  const PoseGraphResult from_file = OptimizePoseGraph(g, o);
  o.cost = PoseGraphCost::kChi2;
  const PoseGraphResult chi2 = OptimizePoseGraph(g, o);
  EXPECT_LT(chordal.F, chordal.initial_F);
  EXPECT_NEAR(chordal.F, from_file.F, 1e-6 * chordal.F);
  EXPECT_GE(chi2.F, chordal.F * (1 - 1e-9));
  EXPECT_LE(chi2.chi2, chordal.chi2 * (1 + 1e-4));  // chi2 is minimized with 2 vec(q) ≈ log map
  const std::string out = testing::MakeTempDir("pose-graph") + "/tiny_out.g2o";
  WriteG2o(out, g, chordal.poses);
  const PoseGraph back = ReadG2o(out);
  ASSERT_EQ(back.vertices.size(), g.vertices.size());
  EXPECT_NEAR(ChordalObjective(back, back.vertices), chordal.F, 1e-6 * chordal.F);
}

TEST(PoseGraph, Se2ChainWithoutVerticesAndErrors) {
  const std::string path = testing::MakeTempDir("pose-graph") + "/chain.g2o";
  {
    std::ofstream f(path);
    f << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 1.5707963 1 0 0 1 0 1\nEDGE_SE2 0 2 2 0 "
         "1.5707963 1 0 0 1 0 1\n";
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

// Issue 18 items 3, 5, 12: information matrices, self-loops, quaternions and connectivity are
// checked when the file is read, with the line named.
void ExpectG2oError(const std::string& text, int line, const std::string& what) {
  const std::string path = testing::MakeTempDir("pose-graph") + "/bad.g2o";
  {
    std::ofstream f(path);
    f << text;
  }
  try {
    ReadG2o(path);
    FAIL() << "expected an InputError for " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(PoseGraph, RejectsBadInformationSelfLoopsQuaternionsAndDisconnectedVertices) {
  const std::string ok2 = "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n";
  ExpectG2oError(ok2 + "EDGE_SE2 1 2 1 0 0 0 0 0 0 0 0\n", 2, "not positive definite");
  ExpectG2oError(ok2 + "EDGE_SE2 1 2 1 0 0 -1 0 0 -1 0 -1\n", 2, "not positive definite");
  ExpectG2oError(ok2 + "EDGE_SE2 1 1 1 0 0 1 0 0 1 0 1\n", 2, "connects a vertex to itself");
  const std::string info6 = " 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n";
  ExpectG2oError(
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n"
      "EDGE_SE3:QUAT 0 0 1 0 0 0 0 0 1" +
          info6,
      3, "connects a vertex to itself");
  ExpectG2oError("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 0\n", 1, "quaternion");
  ExpectG2oError(
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n"
      "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 0" +
          info6,
      3, "quaternion");
  ExpectG2oError(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 7 2 0 0\n"
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n",
      3, "vertex 7 is connected to vertex 0 by no chain");
  ExpectG2oError("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 5 1 0 0 1 0 0 1 0 1\n", 2, "refers to a vertex");
}

// Real data: intel.g2o with one edge's information zeroed is rejected at that edge's line.
TEST(PoseGraph, IntelWithAZeroedInformationIsRejected) {
  const std::string in = kDir + "/intel.g2o";
  std::ifstream src(in);
  if (!src) GTEST_SKIP() << "no " << in;
  const std::string path = testing::MakeTempDir("pose-graph") + "/intel_zeroed.g2o";
  std::ofstream out(path);
  std::string line;
  int n = 0, zeroed_line = 0;
  while (std::getline(src, line)) {
    ++n;
    if (!zeroed_line && line.rfind("EDGE_SE2", 0) == 0) {
      std::istringstream s(line);
      std::string tag, i, j, x, y, t;
      s >> tag >> i >> j >> x >> y >> t;
      line = tag + " " + i + " " + j + " " + x + " " + y + " " + t + " 0 0 0 0 0 0";
      zeroed_line = n;
    }
    out << line << "\n";
  }
  out.close();
  try {
    ReadG2o(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), zeroed_line);
  }
}

}  // namespace
}  // namespace tofslam::backend
