#include "sensors/io/rosbag/rosbag_message_check.h"

#include <cstring>

namespace tofslam {
namespace {

// Walks serialized ROS 1 fields: fixed bytes, length-prefixed strings and arrays.
class Cursor {
 public:
  Cursor(const uint8_t* data, size_t size) : left_(size), data_(data) {}
  bool ok() const { return ok_; }
  bool done() const { return ok_ && left_ == 0; }

  void Skip(uint64_t n) {
    if (!ok_ || n > left_) {
      ok_ = false;
      return;
    }
    data_ += n;
    left_ -= n;
  }
  uint32_t Length() {
    if (!ok_ || left_ < 4) {
      ok_ = false;
      return 0;
    }
    uint32_t v;
    std::memcpy(&v, data_, 4);
    Skip(4);
    return v;
  }
  void String() { Skip(Length()); }
  void Array(uint64_t element_bytes) { Skip(uint64_t{Length()} * element_bytes); }
  void StringArray() {
    for (uint32_t n = Length(); ok_ && n > 0; --n) String();  // each needs >= 4 bytes: bounded
  }
  void Header() {  // std_msgs/Header: seq, stamp, frame_id
    Skip(4 + 8);
    String();
  }

 private:
  size_t left_;
  const uint8_t* data_;
  bool ok_ = true;
};

constexpr uint64_t kPose = 7 * 8, kTwist = 6 * 8, kCovariance = 36 * 8;

}  // namespace

bool MessageBytesFit(const std::string& datatype, const uint8_t* data, size_t size) {
  Cursor c(data, size);
  if (datatype == "sensor_msgs/Image") {
    c.Header(), c.Skip(8), c.String(), c.Skip(1 + 4), c.Array(1);
  } else if (datatype == "sensor_msgs/CompressedImage") {
    c.Header(), c.String(), c.Array(1);
  } else if (datatype == "sensor_msgs/CameraInfo") {
    c.Header(), c.Skip(8), c.String(), c.Array(8), c.Skip((9 + 9 + 12) * 8 + 8 + 4 * 4 + 1);
  } else if (datatype == "sensor_msgs/JointState") {
    c.Header(), c.StringArray(), c.Array(8), c.Array(8), c.Array(8);
  } else if (datatype == "geometry_msgs/PoseStamped") {
    c.Header(), c.Skip(kPose);
  } else if (datatype == "nav_msgs/Odometry") {
    c.Header(), c.String(), c.Skip(kPose + kCovariance + kTwist + kCovariance);
  } else if (datatype == "tf2_msgs/TFMessage") {
    for (uint32_t n = c.Length(); c.ok() && n > 0; --n) c.Header(), c.String(), c.Skip(kPose);
  } else {
    return false;
  }
  return c.done();
}

}  // namespace tofslam
