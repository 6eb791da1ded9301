#include "sensors/io/encoder_fields.h"

#include "sensors/text_table.h"

namespace tofslam {

bool ParseEncoderFields(const std::vector<std::string>& fields, EncoderSample* s,
                        std::string* error) {
  long long left = 0, right = 0;
  if (!TryParseDouble(fields[0], "stamp", &s->stamp, error) ||
      !TryParseInt(fields[1], "left_ticks", &left, error) ||
      !TryParseInt(fields[2], "right_ticks", &right, error)) {
    return false;
  }
  s->left_ticks = left;
  s->right_ticks = right;
  s->has_steering = fields.size() == 4;
  return !s->has_steering || TryParseDouble(fields[3], "steering_rad", &s->steering_rad, error);
}

}  // namespace tofslam
