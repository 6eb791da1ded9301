// PCL IterativeClosestPointWithNormals on the pairs exported by `icp_bench --export DIR`.
// Built by scripts/bench_icp_peers.sh --pcl outside the main build. Prints: name group ms t_err r_err.
// Initial guess: the manifest's (identity when absent), as ours.
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

using Cloud = pcl::PointCloud<pcl::PointNormal>;

static Cloud::Ptr Load(const std::string& path) {
  Cloud::Ptr c(new Cloud);
  std::ifstream in(path);
  pcl::PointNormal p;
  while (in >> p.x >> p.y >> p.z >> p.normal_x >> p.normal_y >> p.normal_z) c->push_back(p);
  return c;
}

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string dir = argv[1];
  std::ifstream manifest(dir + "/manifest.txt");
  std::string line;
  while (std::getline(manifest, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string name, group;
    double max_corr;
    ss >> name >> group >> max_corr;
    Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) ss >> G(r, c);
    double ours_ms, ours_t, ours_r;
    ss >> ours_ms >> ours_t >> ours_r;
    Eigen::Matrix4d guess = Eigen::Matrix4d::Identity();  // the manifest's, identity when absent
    Eigen::Matrix4d read = Eigen::Matrix4d::Identity();
    bool have_guess = true;
    for (int r = 0; r < 3 && have_guess; ++r)
      for (int c = 0; c < 4 && have_guess; ++c) have_guess = static_cast<bool>(ss >> read(r, c));
    if (have_guess) guess = read;
    Cloud::Ptr src = Load(dir + "/" + name + "_src.xyzn"), tgt = Load(dir + "/" + name + "_tgt.xyzn");
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
    icp.setMaxCorrespondenceDistance(max_corr);
    icp.setMaximumIterations(30);
    icp.setTransformationEpsilon(1e-10);
    icp.setEuclideanFitnessEpsilon(1e-10);
    Cloud out;
    const int reps = src->size() < 50000 ? 2 : 1;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) {
      icp.setInputSource(src);
      icp.setInputTarget(tgt);
      icp.align(out, guess.cast<float>());
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / reps;
    const Eigen::Matrix4d T = icp.getFinalTransformation().cast<double>();
    const Eigen::Matrix4d D = T.inverse() * G;
    const double te = D.block<3, 1>(0, 3).norm();
    const double re = std::acos(std::max(-1.0, std::min(1.0, (D.block<3, 3>(0, 0).trace() - 1.0) / 2.0)));
    std::printf("%s %s %.4f %.6f %.6f\n", name.c_str(), group.c_str(), ms, te, re);
    std::fflush(stdout);
  }
  return 0;
}
