#include "sensors/source.h"

#include <chrono>

namespace tofslam {

double SteadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace tofslam
