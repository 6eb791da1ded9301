// Decoding a bag message only after its bytes were checked against its layout: ROS's
// deserializer resizes every array and string to the length the bytes announce before it reads
// them (a damaged CameraInfo asked for 14 GB), so a message whose announced lengths do not fit
// its size is refused instead. Only for the message types the import reads.
#pragma once

#include <ros/serialization.h>
#include <rosbag/message_instance.h>

#include <boost/make_shared.hpp>
#include <cstdint>
#include <memory>
#include <string>

namespace tofslam {

// Largest message decoded (a chunk holds at least one message; see rosbag_record_check.h).
inline constexpr uint32_t kMaxBagMessageBytes = 512u << 20;

// True when `data` is exactly one message of `datatype` ("sensor_msgs/Image", ...) whose every
// announced array and string length fits; false for a known type that does not, and for types
// this check does not know.
bool MessageBytesFit(const std::string& datatype, const uint8_t* data, size_t size);

// The message as M (nullptr when it is another type), or nullptr with *error set when its bytes
// are damaged.
template <class M>
boost::shared_ptr<M> DecodeChecked(const rosbag::MessageInstance& m, std::string* error) {
  if (!m.isType<M>()) return nullptr;
  const uint32_t size = m.size();
  if (size > kMaxBagMessageBytes) {
    *error = "damaged message: it announces " + std::to_string(size) + " bytes";
    return nullptr;
  }
  std::unique_ptr<uint8_t[]> bytes(new uint8_t[size == 0 ? 1 : size]);  // not zero-filled
  ros::serialization::OStream out(bytes.get(), size);
  m.write(out);
  const char* type = ros::message_traits::DataType<M>::value();
  if (!MessageBytesFit(type, bytes.get(), size)) {
    *error = std::string("damaged message: its bytes do not hold a ") + type;
    return nullptr;
  }
  auto msg = boost::make_shared<M>();
  ros::serialization::IStream in(bytes.get(), size);
  ros::serialization::deserialize(in, *msg);
  return msg;
}

}  // namespace tofslam
