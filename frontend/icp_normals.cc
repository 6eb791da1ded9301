// kNN PCA normals.
#include "frontend/icp_normals.h"

#include <Eigen/Eigenvalues>
#include <vector>

#include "frontend/icp_target.h"

namespace tofslam::frontend {

size_t EstimateNormalsKnn(PointCloud* cloud, int k, const Eigen::Vector3f& viewpoint) {
  PointCloud plain;
  plain.points = cloud->points;
  const IcpTarget index(plain, true);
  const PointCloud& pts = index.cloud();  // finite points only
  std::vector<int> nn(k);
  std::vector<float> d2(k);
  PointCloud out;
  out.points.reserve(pts.size());
  out.normals.reserve(pts.size());
  for (const auto& p : pts.points) {
    const int n = index.KNearest(p, k, nn.data(), d2.data());
    if (n < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) mean += pts.points[nn[i]].cast<double>();
    mean /= n;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d d = pts.points[nn[i]].cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    if (es.info() != Eigen::Success || !(es.eigenvalues()(1) > 1e-12)) continue;
    Eigen::Vector3f normal = es.eigenvectors().col(0).cast<float>();
    if (normal.dot(viewpoint - p) < 0) normal = -normal;
    if (!normal.allFinite()) continue;
    out.points.push_back(p);
    out.normals.push_back(normal.normalized());
  }
  *cloud = std::move(out);
  return cloud->size();
}

}  // namespace tofslam::frontend
