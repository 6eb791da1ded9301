// g2o pose graphs (ReadG2o): an accepted graph has positive definite information matrices, no
// self-loops and finite objectives at its initial vertices.
#include <cmath>

#include "backend/pose_graph.h"
#include "sensors/input_error.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = tofslam::fuzz::WriteInput("graph.g2o", data, size);
  try {
    const tofslam::backend::PoseGraph g = tofslam::backend::ReadG2o(path);
    for (const auto& e : g.edges) {
      if (e.i == e.j) tofslam::fuzz::Finding("self-loop accepted");
    }
    const double F = tofslam::backend::ChordalObjective(g, g.vertices);
    const double chi2 = tofslam::backend::Chi2Objective(g, g.vertices);
    if (std::isnan(F) || std::isnan(chi2))
      tofslam::fuzz::Finding("NaN objective on an accepted graph");
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
