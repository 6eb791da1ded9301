#include "backend/pose_graph.h"

#include <Eigen/Eigenvalues>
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

PoseGraph ReadG2o(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open");
  PoseGraph g;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) { throw InputError(path, line_no, what); };
  auto set_dim = [&](int d) {
    if (g.dimension != 0 && g.dimension != d) fail("mixes 2D and 3D elements");
    g.dimension = d;
  };
  std::map<int, int> vertex_lines;
  auto check_edge = [&](PoseGraphEdge* e, const std::string& tag) {
    e->line = line_no;
    if (e->i == e->j)
      fail(tag + ": edge " + std::to_string(e->i) + "-" + std::to_string(e->j) +
           " connects a vertex to itself");
    if (const std::string why = CheckInformation(e->information); !why.empty())
      fail(tag + ": " + why);
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string tag;
    if (!(s >> tag) || tag[0] == '#') continue;
    if (tag == "VERTEX_SE2") {
      set_dim(2);
      int id;
      double v[3];
      if (!(s >> id) || !ReadNumbers<3>(s, v)) fail("VERTEX_SE2: expected id x y theta");
      vertex_lines.emplace(id, line_no);
      if (!g.vertices.emplace(id, Se2ToSe3(v[0], v[1], v[2])).second)
        fail("duplicate vertex " + std::to_string(id));
    } else if (tag == "VERTEX_SE3:QUAT") {
      set_dim(3);
      int id;
      double v[7];
      if (!(s >> id) || !ReadNumbers<7>(s, v))
        fail("VERTEX_SE3:QUAT: expected id x y z qx qy qz qw");
      if (const std::string q = CheckQuaternion(v + 3); !q.empty()) fail("VERTEX_SE3:QUAT: " + q);
      vertex_lines[id] = line_no;
      if (!g.vertices.emplace(id, Pose3(v)).second) fail("duplicate vertex " + std::to_string(id));
    } else if (tag == "EDGE_SE2") {
      set_dim(2);
      PoseGraphEdge e;
      double v[9];
      if (!(s >> e.i >> e.j) || !ReadNumbers<9>(s, v))
        fail("EDGE_SE2: expected i j dx dy dtheta and 6 information values");
      e.T_i_j = Se2ToSe3(v[0], v[1], v[2]);
      e.information = UpperTriangleToMatrix(v + 3, 3);
      check_edge(&e, "EDGE_SE2");
      g.edges.push_back(e);
    } else if (tag == "EDGE_SE3:QUAT") {
      set_dim(3);
      PoseGraphEdge e;
      double v[28];
      if (!(s >> e.i >> e.j) || !ReadNumbers<28>(s, v))
        fail("EDGE_SE3:QUAT: expected i j x y z qx qy qz qw and 21 information values");
      if (const std::string q = CheckQuaternion(v + 3); !q.empty()) fail("EDGE_SE3:QUAT: " + q);
      e.T_i_j = Pose3(v);
      e.information = UpperTriangleToMatrix(v + 7, 6);
      check_edge(&e, "EDGE_SE3:QUAT");
      g.edges.push_back(e);
    } else if (tag == "FIX") {
      continue;  // gauge hints: we always fix the first vertex
    } else {
      fail("unknown element '" + tag + "'");
    }
  }
  if (g.edges.empty()) throw InputError(path, 0, "no edges");
  g.has_vertex_lines = !g.vertices.empty();
  if (!g.has_vertex_lines) {
    // No vertices: chain the odometry edges (i, i+1) from the smallest id.
    std::map<int, const PoseGraphEdge*> odo;
    int first = g.edges.front().i;
    for (const auto& e : g.edges) {
      first = std::min(first, std::min(e.i, e.j));
      if (e.j == e.i + 1) odo.emplace(e.i, &e);
    }
    g.vertices[first] = Eigen::Isometry3d::Identity();
    for (int id = first;; ++id) {
      auto it = odo.find(id);
      if (it == odo.end()) break;
      g.vertices[id + 1] = g.vertices[id] * it->second->T_i_j;
    }
  }
  for (size_t k = 0; k < g.edges.size(); ++k) {
    const auto& e = g.edges[k];
    if (!g.vertices.count(e.i) || !g.vertices.count(e.j))
      throw InputError(path, e.line,
                       "edge " + std::to_string(e.i) + "-" + std::to_string(e.j) +
                           " refers to a vertex that is neither listed nor reachable by chaining "
                           "(i, i+1) edges");
  }
  if (const int* id = FindDisconnectedVertex(g)) {
    const auto it = vertex_lines.find(*id);
    throw InputError(path, it == vertex_lines.end() ? 0 : it->second,
                     "vertex " + std::to_string(*id) + " is connected to vertex " +
                         std::to_string(g.vertices.begin()->first) +
                         " by no chain of edges (its pose would be undetermined)");
  }
  return g;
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
