// The columns of one wheel-encoder reading, "stamp left_ticks right_ticks [steering_rad]": a line
// of a run's odometry.txt (run_reader) and of the live encoder line protocol
// (sensors/live/encoder_line_protocol.h) alike.
#pragma once

#include <string>
#include <vector>

#include "sensors/measurements.h"

namespace tofslam {

// 3 or 4 fields, as they stand (the sender's stamp); false with `error` naming the field.
bool ParseEncoderFields(const std::vector<std::string>& fields, EncoderSample* sample,
                        std::string* error);

}  // namespace tofslam
