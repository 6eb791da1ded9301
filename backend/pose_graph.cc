#include "backend/pose_graph.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "sensors/atomic_file.h"
#include "sensors/geometry.h"
#include "sensors/input_error.h"

namespace tofslam::backend {
namespace {

template <int N>
bool ReadNumbers(std::istringstream& in, double* v) {
  for (int k = 0; k < N; ++k)
    if (!(in >> v[k]) || !std::isfinite(v[k])) return false;
  return true;
}

Eigen::MatrixXd UpperTriangleToMatrix(const double* v, int n) {
  Eigen::MatrixXd I(n, n);
  int k = 0;
  for (int r = 0; r < n; ++r)
    for (int c = r; c < n; ++c) I(r, c) = I(c, r) = v[k++];
  return I;
}

// Empty when `info` is a usable information matrix (symmetric by construction: the file holds
// its upper triangle), otherwise why not.
std::string CheckInformation(const Eigen::MatrixXd& info) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
  if (eig.info() != Eigen::Success) return "information matrix: eigen decomposition failed";
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo > 0.0) || !(lo > 1e-12 * hi)) {
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "information matrix is not positive definite (eigenvalues %.3g .. %.3g)", lo, hi);
    return buf;
  }
  return "";
}

// Empty when the quaternion (qx qy qz qw at v) has unit norm.
std::string CheckQuaternion(const double* v) {
  const double n = Eigen::Vector4d(v[0], v[1], v[2], v[3]).norm();
  if (std::abs(n - 1.0) <= 1e-3) return "";
  char buf[96];
  std::snprintf(buf, sizeof(buf), "quaternion (qx qy qz qw) has norm %.6g, expected 1", n);
  return buf;
}

// The first vertex that no chain of edges connects to the smallest vertex id, or nullptr.
const int* FindDisconnectedVertex(const PoseGraph& g) {
  std::map<int, std::vector<int>> adjacent;
  for (const PoseGraphEdge& e : g.edges) {
    adjacent[e.i].push_back(e.j);
    adjacent[e.j].push_back(e.i);
  }
  std::set<int> seen = {g.vertices.begin()->first};
  std::vector<int> todo = {g.vertices.begin()->first};
  while (!todo.empty()) {
    const int v = todo.back();
    todo.pop_back();
    for (int w : adjacent[v]) {
      if (seen.insert(w).second) todo.push_back(w);
    }
  }
  for (const auto& [id, T] : g.vertices) {
    if (!seen.count(id)) return &id;
  }
  return nullptr;
}

Eigen::Isometry3d Pose3(const double* v) {  // x y z qx qy qz qw
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return T;
}

}  // namespace

namespace {

// No vertices listed: the odometry edges (i, i+1) chained from the smallest id.
void ChainOdometryEdges(PoseGraph* g) {
  std::map<int, const PoseGraphEdge*> odo;
  int first = g->edges.front().i;
  for (const auto& e : g->edges) {
    first = std::min(first, std::min(e.i, e.j));
    if (e.j == e.i + 1) odo.emplace(e.i, &e);
  }
  g->vertices[first] = Eigen::Isometry3d::Identity();
  for (int id = first;; ++id) {
    auto it = odo.find(id);
    if (it == odo.end()) break;
    g->vertices[id + 1] = g->vertices[id] * it->second->T_i_j;
  }
}

// One g2o file being read line by line: the graph so far and the line each vertex was listed on.
class G2oReader {
 public:
  explicit G2oReader(const std::string& path) : path_(path) {}

  void ReadLine(const std::string& line) {
    ++line_no_;
    std::istringstream s(line);
    std::string tag;
    if (!(s >> tag) || tag[0] == '#') return;
    if (tag == "VERTEX_SE2" || tag == "VERTEX_SE3:QUAT") {
      ReadVertex(s, tag);
    } else if (tag == "EDGE_SE2" || tag == "EDGE_SE3:QUAT") {
      ReadEdge(s, tag);
    } else if (tag != "FIX") {  // FIX: gauge hints; we always fix the first vertex
      Fail("unknown element '" + tag + "'");
    }
  }

  // After the last line: vertices chained when none were listed, then every edge's vertices
  // known and every vertex connected to the first.
  PoseGraph Finish() {
    if (g_.edges.empty()) throw InputError(path_, 0, "no edges");
    g_.has_vertex_lines = !g_.vertices.empty();
    if (!g_.has_vertex_lines) ChainOdometryEdges(&g_);
    for (const PoseGraphEdge& e : g_.edges) {
      if (!g_.vertices.count(e.i) || !g_.vertices.count(e.j))
        throw InputError(path_, e.line,
                         "edge " + std::to_string(e.i) + "-" + std::to_string(e.j) +
                             " refers to a vertex that is neither listed nor reachable by "
                             "chaining (i, i+1) edges");
    }
    if (const int* id = FindDisconnectedVertex(g_)) {
      const auto it = vertex_lines_.find(*id);
      throw InputError(path_, it == vertex_lines_.end() ? 0 : it->second,
                       "vertex " + std::to_string(*id) + " is connected to vertex " +
                           std::to_string(g_.vertices.begin()->first) +
                           " by no chain of edges (its pose would be undetermined)");
    }
    return std::move(g_);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(path_, line_no_, what); }

  void SetDimension(int d) {
    if (g_.dimension != 0 && g_.dimension != d) Fail("mixes 2D and 3D elements");
    g_.dimension = d;
  }

  void ReadVertex(std::istringstream& s, const std::string& tag) {
    const bool se2 = tag == "VERTEX_SE2";
    SetDimension(se2 ? 2 : 3);
    int id;
    double v[7];
    if (se2) {
      if (!(s >> id) || !ReadNumbers<3>(s, v)) Fail("VERTEX_SE2: expected id x y theta");
      AddVertex(id, Se2ToSe3(v[0], v[1], v[2]));
      return;
    }
    if (!(s >> id) || !ReadNumbers<7>(s, v)) Fail(tag + ": expected id x y z qx qy qz qw");
    if (const std::string q = CheckQuaternion(v + 3); !q.empty()) Fail(tag + ": " + q);
    AddVertex(id, Pose3(v));
  }

  void AddVertex(int id, const Eigen::Isometry3d& T) {
    vertex_lines_.emplace(id, line_no_);
    if (!g_.vertices.emplace(id, T).second) Fail("duplicate vertex " + std::to_string(id));
  }

  void ReadEdge(std::istringstream& s, const std::string& tag) {
    const bool se2 = tag == "EDGE_SE2";
    SetDimension(se2 ? 2 : 3);
    PoseGraphEdge e;
    double v[28];
    if (se2) {
      if (!(s >> e.i >> e.j) || !ReadNumbers<9>(s, v))
        Fail(tag + ": expected i j dx dy dtheta and 6 information values");
      e.T_i_j = Se2ToSe3(v[0], v[1], v[2]);
      e.information = UpperTriangleToMatrix(v + 3, 3);
    } else {
      if (!(s >> e.i >> e.j) || !ReadNumbers<28>(s, v))
        Fail(tag + ": expected i j x y z qx qy qz qw and 21 information values");
      if (const std::string q = CheckQuaternion(v + 3); !q.empty()) Fail(tag + ": " + q);
      e.T_i_j = Pose3(v);
      e.information = UpperTriangleToMatrix(v + 7, 6);
    }
    e.line = line_no_;
    if (e.i == e.j)
      Fail(tag + ": edge " + std::to_string(e.i) + "-" + std::to_string(e.j) +
           " connects a vertex to itself");
    if (const std::string why = CheckInformation(e.information); !why.empty())
      Fail(tag + ": " + why);
    g_.edges.push_back(e);
  }

  std::string path_;
  int line_no_ = 0;
  PoseGraph g_;
  std::map<int, int> vertex_lines_;
};

}  // namespace

PoseGraph ReadG2o(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open");
  G2oReader reader(path);
  std::string line;
  while (std::getline(in, line)) reader.ReadLine(line);
  return reader.Finish();
}

void WriteG2o(const std::string& path, const PoseGraph& g,
              const std::map<int, Eigen::Isometry3d>& poses) {
  std::ostringstream out;
  out << std::setprecision(15);
  for (const auto& [id, T] : poses) {
    if (g.dimension == 2) {
      const Eigen::Vector3d p = Se3ToSe2(T);
      out << "VERTEX_SE2 " << id << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    } else {
      const Eigen::Quaterniond q(T.linear());
      const Eigen::Vector3d t = T.translation();
      out << "VERTEX_SE3:QUAT " << id << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' '
          << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
    }
  }
  for (const auto& e : g.edges) {
    const int n = static_cast<int>(e.information.rows());
    if (g.dimension == 2) {
      const Eigen::Vector3d p = Se3ToSe2(e.T_i_j);
      out << "EDGE_SE2 " << e.i << ' ' << e.j << ' ' << p.x() << ' ' << p.y() << ' ' << p.z();
    } else {
      const Eigen::Quaterniond q(e.T_i_j.linear());
      const Eigen::Vector3d t = e.T_i_j.translation();
      out << "EDGE_SE3:QUAT " << e.i << ' ' << e.j << ' ' << t.x() << ' ' << t.y() << ' ' << t.z()
          << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w();
    }
    for (int r = 0; r < n; ++r)
      for (int c = r; c < n; ++c) out << ' ' << e.information(r, c);
    out << '\n';
  }
  WriteFileAtomic(path, out.str());
}

void ChordalWeights(const PoseGraphEdge& e, int dimension, double* tau, double* kappa) {
  if (dimension == 2) {
    *tau = 2.0 / e.information.topLeftCorner<2, 2>().inverse().trace();
    *kappa = e.information(2, 2);
  } else {
    *tau = 3.0 / e.information.topLeftCorner<3, 3>().inverse().trace();
    *kappa = 3.0 / (2.0 * e.information.bottomRightCorner<3, 3>().inverse().trace());
  }
}

double ChordalObjective(const PoseGraph& g, const std::map<int, Eigen::Isometry3d>& poses) {
  double F = 0.0;
  for (const auto& e : g.edges) {
    double tau, kappa;
    ChordalWeights(e, g.dimension, &tau, &kappa);
    const Eigen::Isometry3d& Ti = poses.at(e.i);
    const Eigen::Isometry3d& Tj = poses.at(e.j);
    F += kappa * (Tj.linear() - Ti.linear() * e.T_i_j.linear()).squaredNorm() +
         tau * (Tj.translation() - Ti.translation() - Ti.linear() * e.T_i_j.translation())
                   .squaredNorm();
  }
  // 2D rotations live in the top-left 2x2 (the z row/column are identical and cancel).
  return F;
}

double Chi2Objective(const PoseGraph& g, const std::map<int, Eigen::Isometry3d>& poses) {
  double chi2 = 0.0;
  for (const auto& e : g.edges) {
    const Eigen::Isometry3d& Ti = poses.at(e.i);
    const Eigen::Isometry3d& Tj = poses.at(e.j);
    const Eigen::Isometry3d pred = Ti.inverse() * Tj;
    const Eigen::Vector3d dt =
        e.T_i_j.linear().transpose() * (pred.translation() - e.T_i_j.translation());
    const Eigen::Vector3d dr = LogSO3(e.T_i_j.linear().transpose() * pred.linear());
    if (g.dimension == 2) {
      const Eigen::Vector3d err(dt.x(), dt.y(), dr.z());
      chi2 += err.dot(e.information * err);
    } else {
      Vector6d err;
      err << dt, dr;
      chi2 += err.dot(e.information * err);
    }
  }
  return chi2;
}

}  // namespace tofslam::backend
