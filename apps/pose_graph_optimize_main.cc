// pose_graph_optimize IN.g2o OUT.g2o [--cost chi2|chordal] [--init chordal|file]: batch pose-graph
// optimization with Ceres; prints both objectives (F = SE-Sync's chordal objective, chi2 = g2o's)
// before and after, and writes every vertex with its optimized value in IN's vertex types.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>

#include "backend/pose_graph.h"
#include "backend/pose_graph_optimizer.h"
#include "sensors/interrupt_cleanup.h"

namespace {

using tofslam::backend::PoseGraphCost;
using tofslam::backend::PoseGraphInit;

struct Args {
  std::string in, out;
  tofslam::backend::PoseGraphOptions options;
};

int Run(const Args& a) {
  const tofslam::backend::PoseGraph graph = tofslam::backend::ReadG2o(a.in);
  std::cerr << "pose_graph_optimize: " << a.in << ": " << graph.vertices.size() << " vertices, "
            << graph.edges.size() << " edges, " << graph.dimension << "D; optimizing "
            << tofslam::backend::PoseGraphCostName(a.options.cost) << " from "
            << tofslam::backend::PoseGraphInitName(a.options.init) << "\n";
  const tofslam::backend::PoseGraphResult r = tofslam::backend::OptimizePoseGraph(graph, a.options);
  // Never write a graph the optimizer broke (the reader's checks should make this impossible).
  for (const auto& [id, T] : r.poses) {
    if (!T.matrix().allFinite()) {
      throw std::runtime_error("the optimization produced a non-finite pose for vertex " +
                               std::to_string(id) + "; " + a.out + " not written");
    }
  }
  tofslam::backend::WriteG2o(a.out, graph, r.poses);
  std::printf("vertices %zu\nedges %zu\ncost %s\ninit %s\n", graph.vertices.size(),
              graph.edges.size(), tofslam::backend::PoseGraphCostName(a.options.cost),
              tofslam::backend::PoseGraphInitName(a.options.init));
  std::printf("initial_F %.6g\ninitial_chi2 %.6g\n", r.initial_F, r.initial_chi2);
  std::printf("F %.6g\nchi2 %.6g\nobjective %.6g\n", r.F, r.chi2,
              a.options.cost == PoseGraphCost::kChordal ? r.F : r.chi2);
  std::printf("iterations %d\nconverged %d\ninit_s %.3f\nsolve_s %.3f\n", r.iterations,
              r.converged ? 1 : 0, r.init_s, r.solve_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tofslam::InstallInterruptCleanup();  // no orphan temporary files on SIGINT / SIGTERM
  CLI::App app{"Batch pose-graph optimization of a g2o file (Ceres)"};
  Args a;
  app.add_option("in", a.in, "input .g2o")->required()->check(CLI::ExistingFile);
  app.add_option("out", a.out, "output .g2o")->required();
  const std::map<std::string, PoseGraphCost> costs{{"chi2", PoseGraphCost::kChi2},
                                                   {"chordal", PoseGraphCost::kChordal}};
  const std::map<std::string, PoseGraphInit> inits{{"chordal", PoseGraphInit::kChordal},
                                                   {"file", PoseGraphInit::kFile}};
  app.add_option("--cost", a.options.cost, "objective: chi2 (g2o) or chordal (SE-Sync F)")
      ->transform(CLI::CheckedTransformer(costs));
  app.add_option("--init", a.options.init,
                 "initialization: chordal relaxation or the file's vertices")
      ->transform(CLI::CheckedTransformer(inits));
  app.add_option("--max-iterations", a.options.max_iterations, "Levenberg-Marquardt iterations");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(a);
  } catch (const std::exception& e) {
    std::cerr << "pose_graph_optimize: error: " << e.what() << "\n";
    return 1;
  }
}
