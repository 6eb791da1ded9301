#include "sensors/io/rosbag/rosbag_import.h"

#include <stdexcept>

#ifndef TOFSLAM_HAVE_ROSBAG

namespace tofslam {

bool RosbagSupported() { return false; }

RosbagImportResult ImportRosbag(const std::string&, const std::string&,
                                const RosbagImportOptions&) {
  throw std::runtime_error(
      "built without ROS bag support: install librosbag-dev libsensor-msgs-dev libnav-msgs-dev "
      "libgeometry-msgs-dev libtf2-msgs-dev (scripts/setup.sh does) and rebuild");
}

}  // namespace tofslam

#else

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "sensors/input_error.h"
#include "sensors/io/image_io.h"
#include "sensors/io/rosbag/rosbag_message_check.h"
#include "sensors/io/rosbag/rosbag_record_check.h"
#include "sensors/io/rosbag/rosbag_tf_tree.h"
#include "sensors/io/run_config_io.h"
#include "sensors/io/run_writer.h"
#include "sensors/io/staging_dir.h"
#include "sensors/landmark_map.h"

namespace tofslam {
namespace {

namespace fs = std::filesystem;
using Topics = std::map<std::string, std::string>;  // topic -> message type

// The topics the import reads, with the types that decide how.
struct TopicPlan {
  std::string depth, amplitude, color, depth_info, color_info, joints, odometry, groundtruth;
  std::string gt_tf_parent, gt_tf_child;  // ground truth from /tf (both set) instead of a topic
  std::string depth_encoding;             // of the first depth message
  bool color_compressed = false;
};

// Where a message came from, for error messages: "topic /x message 12".
struct MessageRef {
  std::string bag, topic;
  size_t index = 0;
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(bag, 0, "topic " + topic + " message " + std::to_string(index) + ": " + what);
  }
};

std::string ListForError(const Topics& topics) {
  std::string s;
  for (const auto& [topic, type] : topics) s += (s.empty() ? "" : ", ") + topic + " (" + type + ")";
  return s.empty() ? "none" : s;
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

bool IsDepthEncoding(const std::string& e) { return e == "16UC1" || e == "32FC1" || e == "mono16"; }
bool IsColorEncoding(const std::string& e) {
  return e == "rgb8" || e == "bgr8" || e == "mono8" || e == "rgba8" || e == "bgra8";
}
bool NamesAmplitude(const std::string& topic) {
  return Contains(topic, "amplitude") || Contains(topic, "intensity") || Contains(topic, "/ir");
}

Topics ListTopics(const rosbag::Bag& bag) {
  Topics topics;
  rosbag::View view(bag, ros::Time(0, 0), ros::TIME_MAX);  // TIME_MIN would skip stamp 0
  for (const rosbag::ConnectionInfo* c : view.getConnections()) topics[c->topic] = c->datatype;
  return topics;
}

template <class M>
boost::shared_ptr<M> FirstMessage(const rosbag::Bag& bag, const std::string& topic) {
  if (topic.empty()) return nullptr;
  rosbag::View view(bag, rosbag::TopicQuery(topic), ros::Time(0, 0), ros::TIME_MAX);
  size_t index = 0;
  for (const rosbag::MessageInstance& m : view) {
    std::string error;
    if (auto msg = DecodeChecked<M>(m, &error)) return msg;
    if (!error.empty()) {
      throw InputError(bag.getFileName(), 0,
                       "topic " + topic + " message " + std::to_string(index) + ": " + error);
    }
    ++index;
  }
  return nullptr;
}

std::string FirstImageEncoding(const rosbag::Bag& bag, const std::string& topic) {
  const auto img = FirstMessage<sensor_msgs::Image>(bag, topic);
  return img ? img->encoding : "";
}

// The one candidate, the flag's choice (which must exist with an accepted type), or an error.
std::string Choose(const std::string& what, const std::string& flag_value, const std::string& flag,
                   const std::vector<std::string>& candidates, const Topics& topics,
                   const std::string& bag, bool required) {
  if (!flag_value.empty()) {
    if (!topics.count(flag_value)) {
      throw InputError(
          bag, 0,
          what + " topic " + flag_value + " is not in the bag; it has: " + ListForError(topics));
    }
    return flag_value;
  }
  if (candidates.size() == 1) return candidates.front();
  if (candidates.empty() && !required) return "";
  std::string names;
  for (const std::string& c : candidates) names += " " + c;
  throw InputError(
      bag, 0,
      candidates.empty()
          ? "no " + what + " topic; the bag has: " + ListForError(topics)
          : "several " + what + " topics (" + names.substr(1) + "): choose one with " + flag);
}

// A CameraInfo topic beside an image topic: /ns/camera_info for /ns/image (TUM's layout) and
// for image_transport's /ns/image/compressed.
std::string InfoTopicFor(const Topics& topics, const std::string& image_topic) {
  if (image_topic.empty()) return "";
  fs::path image(image_topic);
  if (image.filename() == "compressed") image = image.parent_path();
  const std::string ns = image.parent_path().string();
  for (const auto& [topic, type] : topics) {
    if (type == "sensor_msgs/CameraInfo" && fs::path(topic).parent_path().string() == ns)
      return topic;
  }
  return "";
}

// --groundtruth-tf PARENT:CHILD: the /tf topic is the ground truth (no topic flag beside it).
void GroundTruthFromTf(const RosbagImportOptions& o, const Topics& topics, const std::string& path,
                       TopicPlan* p) {
  const size_t colon = o.groundtruth_tf.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == o.groundtruth_tf.size()) {
    throw InputError(path, 0, "--groundtruth-tf '" + o.groundtruth_tf + "' is not PARENT:CHILD");
  }
  if (!o.groundtruth_topic.empty()) {
    throw InputError(path, 0, "give either --groundtruth-topic or --groundtruth-tf, not both");
  }
  if (!topics.count("/tf")) throw InputError(path, 0, "--groundtruth-tf: the bag has no /tf topic");
  p->gt_tf_parent = TfFrameName(o.groundtruth_tf.substr(0, colon));
  p->gt_tf_child = TfFrameName(o.groundtruth_tf.substr(colon + 1));
  p->groundtruth = "/tf";
}

TopicPlan FindTopics(const rosbag::Bag& bag, const Topics& topics, const RosbagImportOptions& o,
                     const std::string& path) {
  std::vector<std::string> depth, amplitude, color, compressed, joints, poses, odometry;
  std::map<std::string, std::string> encodings;
  for (const auto& [topic, type] : topics) {
    if (type == "sensor_msgs/Image") {
      const std::string e = encodings[topic] = FirstImageEncoding(bag, topic);
      if (IsDepthEncoding(e)) (NamesAmplitude(topic) ? amplitude : depth).push_back(topic);
      if (IsColorEncoding(e)) color.push_back(topic);
    }
    if (type == "sensor_msgs/CompressedImage") compressed.push_back(topic);
    if (type == "sensor_msgs/JointState") joints.push_back(topic);
    if (type == "geometry_msgs/PoseStamped") poses.push_back(topic);
    if (type == "nav_msgs/Odometry" && topic != o.groundtruth_topic) odometry.push_back(topic);
  }
  TopicPlan p;
  p.depth = Choose("depth image", o.depth_topic, "--depth-topic", depth, topics, path, true);
  p.amplitude = Choose("amplitude image", o.amplitude_topic, "--amplitude-topic", amplitude, topics,
                       path, false);
  if (color.empty()) color = compressed;
  p.color = Choose("colour image", o.color_topic, "--color-topic", color, topics, path, false);
  p.color_compressed = !p.color.empty() && topics.at(p.color) == "sensor_msgs/CompressedImage";
  p.joints =
      Choose("JointState", o.joint_state_topic, "--joint-state-topic", joints, topics, path, false);
  p.groundtruth = Choose("ground-truth pose", o.groundtruth_topic, "--groundtruth-topic", poses,
                         topics, path, false);
  if (!p.joints.empty() && o.odometry_topic.empty()) odometry.clear();  // ticks are the odometry
  p.odometry =
      Choose("Odometry", o.odometry_topic, "--odometry-topic", odometry, topics, path, false);
  if (!o.groundtruth_tf.empty()) GroundTruthFromTf(o, topics, path, &p);
  p.depth_encoding = encodings[p.depth];
  p.depth_info = InfoTopicFor(topics, p.depth);
  p.color_info = InfoTopicFor(topics, p.color);
  return p;
}

CameraIntrinsics IntrinsicsFrom(const sensor_msgs::CameraInfo& info, const MessageRef& where) {
  CameraIntrinsics k;
  k.width_px = static_cast<int>(info.width);
  k.height_px = static_cast<int>(info.height);
  k.fx_px = info.K[0], k.fy_px = info.K[4], k.cx_px = info.K[2], k.cy_px = info.K[5];
  for (size_t i = 0; i < std::min<size_t>(5, info.D.size()); ++i) k.distortion[i] = info.D[i];
  if (!info.D.empty() && info.distortion_model != "plumb_bob" &&
      info.distortion_model != "rational_polynomial") {
    where.Fail("distortion model '" + info.distortion_model + "' is not supported (plumb_bob is)");
  }
  if (const std::string e = k.Validate(); !e.empty()) where.Fail("camera_info: " + e);
  return k;
}

std::string FrameOf(const rosbag::Bag& bag, const std::string& topic, bool compressed) {
  if (compressed) {
    const auto m = FirstMessage<sensor_msgs::CompressedImage>(bag, topic);
    return m ? m->header.frame_id : "";
  }
  const auto m = FirstMessage<sensor_msgs::Image>(bag, topic);
  return m ? m->header.frame_id : "";
}

// Messages per second of a topic (record times), or `fallback` with fewer than two messages.
double TopicRateHz(const rosbag::Bag& bag, const std::string& topic, double fallback) {
  if (topic.empty()) return fallback;
  rosbag::View view(bag, rosbag::TopicQuery(topic), ros::Time(0, 0), ros::TIME_MAX);
  const double span = (view.getEndTime() - view.getBeginTime()).toSec();
  return view.size() >= 2 && span > 0.0 ? (view.size() - 1) / span : fallback;
}

// run.yaml from the template and what the bag carries: intrinsics and the mounts.
RunConfig MakeConfig(const rosbag::Bag& bag, const Topics& topics, const TopicPlan& p,
                     const RosbagImportOptions& o, const std::string& path) {
  RunConfig c = o.calibration_yaml.empty() ? RunConfig{} : LoadRunConfig(o.calibration_yaml);
  c.name = fs::path(path).stem().string();
  c.groundtruth_frame =
      o.groundtruth_is_camera ? GroundTruthFrame::kCamera : GroundTruthFrame::kBase;
  if (const auto info = FirstMessage<sensor_msgs::CameraInfo>(bag, p.depth_info)) {
    c.tof.intrinsics = IntrinsicsFrom(*info, {path, p.depth_info, 0});
  } else if (o.calibration_yaml.empty()) {
    throw InputError(
        path, 0,
        "no CameraInfo beside " + p.depth + " (give the intrinsics with --calibration RUN.yaml)");
  }
  c.has_rgb = !p.color.empty();
  if (const auto info = FirstMessage<sensor_msgs::CameraInfo>(bag, p.color_info)) {
    c.rgb.intrinsics = IntrinsicsFrom(*info, {path, p.color_info, 0});
  } else if (c.has_rgb && o.calibration_yaml.empty()) {
    throw InputError(
        path, 0,
        "no CameraInfo beside " + p.color + " (give the intrinsics with --calibration RUN.yaml)");
  }
  if (!p.joints.empty() && !c.has_wheels) {
    throw InputError(path, 0,
                     "topic " + p.joints +
                         ": wheel ticks need the wheel geometry (give --calibration RUN.yaml with "
                         "a wheels section)");
  }
  if (p.joints.empty())
    c.has_wheels = false;  // the template's wheels describe ticks the run has not
  if (o.calibration_yaml
          .empty()) {  // a depth camera of any kind: rates from the bag, no phase wrap
    c.tof.modulation_frequency_hz = 1e6;  // unambiguous range 150 m
    c.tof.rate_hz = TopicRateHz(bag, p.depth, c.tof.rate_hz);
    c.rgb.rate_hz = TopicRateHz(bag, p.color, c.rgb.rate_hz);
  }
  const RosbagTfTree tf = ReadTfTree(bag, topics);
  const std::string depth_frame = FrameOf(bag, p.depth, false);
  if (const auto T = tf.Lookup(o.base_frame, depth_frame)) c.T_base_cam = *T;
  if (c.has_rgb) {
    if (const auto T = tf.Lookup(depth_frame, FrameOf(bag, p.color, p.color_compressed)))
      c.T_cam_rgb = *T;
  }
  if (const std::string e = c.Validate(); !e.empty())
    throw InputError(path, 0, "the imported calibration: " + e);
  return c;
}

// Header stamps of one topic must increase.
class StampCheck {
 public:
  double Next(const ros::Time& t, const MessageRef& where) {
    const double s = t.toSec();
    if (!std::isfinite(s)) where.Fail("stamp is not a number");
    if (last_ && s <= *last_)
      where.Fail("stamp " + std::to_string(s) + " is not after the previous one");
    last_ = s;
    return s;
  }

  std::optional<double> last() const { return last_; }

 private:
  std::optional<double> last_;
};

// A depth image in PNG units: 16UC1 / mono16 millimetres rescaled, 32FC1 metres; NaN, inf and
// non-positive values are invalid pixels (0), as in the ROS depth conventions (REP 118).
ImageU16 DepthFromImage(const sensor_msgs::Image& m, double scale_per_m, const MessageRef& where) {
  const bool is_float = m.encoding == "32FC1";
  if (!IsDepthEncoding(m.encoding))
    where.Fail("encoding '" + m.encoding + "' is not a depth encoding (16UC1, 32FC1)");
  const size_t bpp = is_float ? 4 : 2;
  if (m.width == 0 || m.height == 0 || m.step < m.width * bpp ||
      m.data.size() < static_cast<size_t>(m.step) * m.height) {
    where.Fail("image data does not match its width, height and step");
  }
  ImageU16 out(static_cast<int>(m.width), static_cast<int>(m.height));
  const bool swap = m.is_bigendian != 0;
  constexpr bool kLittleEndianHost = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
  if (!is_float && !swap && kLittleEndianHost &&
      scale_per_m == 1000.0) {  // millimetres as they are
    for (uint32_t y = 0; y < m.height; ++y) {
      std::memcpy(&out.at(0, static_cast<int>(y)), m.data.data() + static_cast<size_t>(y) * m.step,
                  2 * m.width);
    }
    return out;
  }
  for (uint32_t y = 0; y < m.height; ++y) {
    const uint8_t* row = m.data.data() + static_cast<size_t>(y) * m.step;
    for (uint32_t x = 0; x < m.width; ++x) {
      uint8_t b[4];
      for (size_t i = 0; i < bpp; ++i) b[i] = row[x * bpp + (swap ? bpp - 1 - i : i)];
      double metres;
      if (is_float) {
        float f;
        std::memcpy(&f, b, 4);
        metres = f;
      } else {
        uint16_t v;
        std::memcpy(&v, b, 2);
        metres = v / 1000.0;
      }
      const double value = std::round(metres * scale_per_m);
      out.at(static_cast<int>(x), static_cast<int>(y)) =
          std::isfinite(value) && value > 0.0 && value <= 65535.0 ? static_cast<uint16_t>(value)
                                                                  : 0;
    }
  }
  return out;
}

ImageRgb8 ColorFromImage(const sensor_msgs::Image& m, const MessageRef& where) {
  if (!IsColorEncoding(m.encoding))
    where.Fail("encoding '" + m.encoding +
               "' is not a colour encoding (rgb8, bgr8, mono8, rgba8, bgra8)");
  const size_t ch = m.encoding == "mono8" ? 1 : (m.encoding.size() == 5 ? 4 : 3);
  if (m.width == 0 || m.height == 0 || m.step < m.width * ch ||
      m.data.size() < static_cast<size_t>(m.step) * m.height) {
    where.Fail("image data does not match its width, height and step");
  }
  const bool bgr = m.encoding[0] == 'b';
  ImageRgb8 out(static_cast<int>(m.width), static_cast<int>(m.height));
  if (m.encoding == "rgb8") {  // our layout: copy the rows
    for (uint32_t y = 0; y < m.height; ++y) {
      std::memcpy(out.px(0, static_cast<int>(y)), m.data.data() + static_cast<size_t>(y) * m.step,
                  3 * m.width);
    }
    return out;
  }
  for (uint32_t y = 0; y < m.height; ++y) {
    const uint8_t* row = m.data.data() + static_cast<size_t>(y) * m.step;
    for (uint32_t x = 0; x < m.width; ++x) {
      const uint8_t* p = row + x * ch;
      uint8_t* q = out.px(static_cast<int>(x), static_cast<int>(y));
      if (ch == 1) {
        q[0] = q[1] = q[2] = p[0];
      } else {
        q[0] = p[bgr ? 2 : 0], q[1] = p[1], q[2] = p[bgr ? 0 : 2];
      }
    }
  }
  return out;
}

// Wheel angles (rad) -> encoder ticks; the steering joint's angle is the steering angle.
EncoderSample TicksFromJoints(const sensor_msgs::JointState& m,
                              const std::array<std::string, 3>& names,
                              const WheelParameters& wheels, double stamp,
                              const MessageRef& where) {
  auto position = [&](const std::string& name) -> std::optional<double> {
    for (size_t i = 0; i < m.name.size(); ++i) {
      if (m.name[i] != name) continue;
      if (i >= m.position.size()) where.Fail("joint " + name + " has no position");
      if (!std::isfinite(m.position[i])) where.Fail("joint " + name + " position is not a number");
      return m.position[i];
    }
    return std::nullopt;
  };
  EncoderSample s;
  s.stamp = stamp;
  const auto left = position(names[0]), right = position(names[1]);
  if (!left || !right)
    where.Fail("no position for the wheel joints " + names[0] + " and " + names[1]);
  const double ticks_per_rad = wheels.ticks_per_revolution / (2.0 * M_PI);
  s.left_ticks = std::llround(*left * ticks_per_rad);
  s.right_ticks = std::llround(*right * ticks_per_rad);
  if (!names[2].empty()) {
    const auto steer = position(names[2]);
    if (!steer) where.Fail("no position for the steering joint " + names[2]);
    s.has_steering = true;
    s.steering_rad = *steer;
  }
  return s;
}

// The wheel joint names: the flags', or those containing left / right / steer.
std::array<std::string, 3> WheelJoints(const rosbag::Bag& bag, const std::string& topic,
                                       const RosbagImportOptions& o, const std::string& path) {
  if (!o.wheel_joints[0].empty()) return o.wheel_joints;
  std::array<std::string, 3> names;
  if (const auto m = FirstMessage<sensor_msgs::JointState>(bag, topic)) {
    for (const std::string& n : m->name) {
      if (Contains(n, "left") && names[0].empty()) names[0] = n;
      if (Contains(n, "right") && names[1].empty()) names[1] = n;
      if (Contains(n, "steer") && names[2].empty()) names[2] = n;
    }
  }
  if (names[0].empty() || names[1].empty()) {
    throw InputError(path, 0,
                     "topic " + topic +
                         ": no joints named left / right: choose them with --wheel-joints "
                         "LEFT,RIGHT[,STEERING]");
  }
  return names;
}

Eigen::Isometry3d PoseFromMsg(const geometry_msgs::Pose& p, const MessageRef& where) {
  const Eigen::Vector3d t(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  if (!t.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-3) {
    where.Fail("pose is not finite or its quaternion is not a unit quaternion");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

// Reads every chosen topic in time order into the writer.
class MessageReader {
 public:
  MessageReader(const rosbag::Bag& bag, const TopicPlan& plan, const RunConfig& config,
                const RosbagImportOptions& o, std::string path, RunWriter* writer,
                std::string staging)
      : bag_(bag),
        plan_(plan),
        config_(config),
        o_(o),
        path_(std::move(path)),
        writer_(writer),
        staging_(std::move(staging)) {}

  RosbagImportResult Read() {
    if (!plan_.joints.empty()) joints_ = WheelJoints(bag_, plan_.joints, o_, path_);
    ReadAmplitude();
    std::vector<std::string> topics{plan_.depth};
    for (const std::string& t : {plan_.color, plan_.joints, plan_.odometry, plan_.groundtruth}) {
      if (!t.empty()) topics.push_back(t);
    }
    rosbag::View view(bag_, rosbag::TopicQuery(topics), ros::Time(0, 0), ros::TIME_MAX);
    size_t done = 0;
    const size_t total = view.size();
    for (const rosbag::MessageInstance& m : view) {
      const MessageRef where{path_, m.getTopic(), counts_[m.getTopic()]++};
      if (m.getTopic() == plan_.depth)
        AddDepth(m, where);
      else if (m.getTopic() == plan_.color)
        AddColor(m, where);
      else if (m.getTopic() == plan_.joints)
        AddJoints(m, where);
      else if (m.getTopic() == plan_.odometry)
        AddOdometry(m, where);
      else
        AddGroundTruth(m, where);
      if (o_.progress && (++done % 100 == 0 || done == total)) o_.progress(done, total);
    }
    result_.depth_topic = plan_.depth, result_.color_topic = plan_.color;
    result_.odometry_topic = plan_.odometry;
    return result_;
  }

 private:
  template <class M>
  boost::shared_ptr<M> Instantiate(const rosbag::MessageInstance& m, const MessageRef& where) {
    std::string error;
    auto msg = DecodeChecked<M>(m, &error);
    if (!error.empty()) where.Fail(error);
    if (!msg) where.Fail("cannot be read as " + m.getDataType());
    return msg;
  }

  void ReadAmplitude() {
    if (plan_.amplitude.empty()) return;
    rosbag::View view(bag_, rosbag::TopicQuery(plan_.amplitude), ros::Time(0, 0), ros::TIME_MAX);
    StampCheck stamps;
    size_t index = 0;
    for (const rosbag::MessageInstance& m : view) {
      const MessageRef where{path_, plan_.amplitude, index++};
      const auto img = Instantiate<sensor_msgs::Image>(m, where);
      stamps.Next(img->header.stamp, where);
      amplitude_[img->header.stamp.toNSec()] = DepthFromImage(*img, 1000.0, where);  // raw values
    }
  }

  void AddDepth(const rosbag::MessageInstance& m, const MessageRef& where) {
    const auto img = Instantiate<sensor_msgs::Image>(m, where);
    DepthFrame f;
    f.stamp = depth_stamps_.Next(img->header.stamp, where);
    f.depth = DepthFromImage(*img, config_.tof.depth_scale_per_m, where);
    const auto a = amplitude_.find(img->header.stamp.toNSec());
    if (a != amplitude_.end()) f.amplitude = a->second, ++result_.amplitude_frames;
    writer_->AddDepth(f);
    ++result_.depth_frames;
  }

  void AddColor(const rosbag::MessageInstance& m, const MessageRef& where) {
    if (!plan_.color_compressed) {
      const auto img = Instantiate<sensor_msgs::Image>(m, where);
      writer_->AddColor(
          {color_stamps_.Next(img->header.stamp, where), ColorFromImage(*img, where)});
    } else {
      const auto img = Instantiate<sensor_msgs::CompressedImage>(m, where);
      const double stamp = color_stamps_.Next(img->header.stamp, where);
      const bool png = Contains(img->format, "png");
      if (!png && !Contains(img->format, "jpeg") && !Contains(img->format, "jpg")) {
        where.Fail("compressed format '" + img->format + "' is neither jpeg nor png");
      }
      const std::string tmp = staging_ + "/.compressed" + (png ? ".png" : ".jpg");
      std::ofstream(tmp, std::ios::binary)
          .write(reinterpret_cast<const char*>(img->data.data()),
                 static_cast<std::streamsize>(img->data.size()));
      try {
        ReadColorImage(tmp);  // validates before the byte copy
      } catch (const std::exception& e) {
        where.Fail(std::string("the compressed image does not decode: ") + e.what());
      }
      writer_->AddColorFile(stamp, tmp);
      fs::remove(tmp);
    }
    ++result_.color_images;
  }

  void AddJoints(const rosbag::MessageInstance& m, const MessageRef& where) {
    const auto js = Instantiate<sensor_msgs::JointState>(m, where);
    const double stamp = joint_stamps_.Next(js->header.stamp, where);
    writer_->AddEncoder(TicksFromJoints(*js, joints_, config_.wheels, stamp, where));
    ++result_.encoder_samples;
  }

  // The pose of child_frame_id in the odometry frame; its twist covariance (ROS order x y z, rot
  // x y z = our tangent order) over the interval since the previous message.
  void AddOdometry(const rosbag::MessageInstance& m, const MessageRef& where) {
    const auto od = Instantiate<nav_msgs::Odometry>(m, where);
    OdometryPoseSample s;
    const std::optional<double> previous = odometry_stamps_.last();
    s.stamp = odometry_stamps_.Next(od->header.stamp, where);
    s.T_odom_base = PoseFromMsg(od->pose.pose, where);
    Vector6d var;
    for (int i = 0; i < 6; ++i) var(i) = od->twist.covariance[static_cast<size_t>(7 * i)];
    if (!var.allFinite() || (var.array() < 0).any()) {
      where.Fail("the twist covariance has a negative or non-finite variance");
    }
    if (previous) s.increment_covariance = (var * (s.stamp - *previous)).asDiagonal();
    writer_->AddOdometryPose(s);
    ++result_.odometry_poses;
  }

  // The transforms PARENT -> CHILD of one /tf message (frames compared without a leading '/').
  void AddGroundTruthTf(const rosbag::MessageInstance& m, const MessageRef& where) {
    const auto tf = Instantiate<tf2_msgs::TFMessage>(m, where);
    for (const geometry_msgs::TransformStamped& t : tf->transforms) {
      if (TfFrameName(t.header.frame_id) != plan_.gt_tf_parent ||
          TfFrameName(t.child_frame_id) != plan_.gt_tf_child) {
        continue;
      }
      geometry_msgs::Pose pose;
      pose.position.x = t.transform.translation.x;
      pose.position.y = t.transform.translation.y;
      pose.position.z = t.transform.translation.z;
      pose.orientation = t.transform.rotation;
      writer_->AddGroundTruth(gt_stamps_.Next(t.header.stamp, where), PoseFromMsg(pose, where));
      ++result_.groundtruth_poses;
    }
  }

  void AddGroundTruth(const rosbag::MessageInstance& m, const MessageRef& where) {
    if (!plan_.gt_tf_parent.empty()) return AddGroundTruthTf(m, where);
    std::string error;
    const auto ps = DecodeChecked<geometry_msgs::PoseStamped>(m, &error);
    const auto od = ps || !error.empty() ? nullptr : DecodeChecked<nav_msgs::Odometry>(m, &error);
    if (!error.empty()) where.Fail(error);
    if (ps) {
      writer_->AddGroundTruth(gt_stamps_.Next(ps->header.stamp, where),
                              PoseFromMsg(ps->pose, where));
    } else if (od) {
      writer_->AddGroundTruth(gt_stamps_.Next(od->header.stamp, where),
                              PoseFromMsg(od->pose.pose, where));
    } else {
      where.Fail("ground truth must be geometry_msgs/PoseStamped or nav_msgs/Odometry, not " +
                 m.getDataType());
    }
    ++result_.groundtruth_poses;
  }

  const rosbag::Bag& bag_;
  const TopicPlan& plan_;
  const RunConfig& config_;
  const RosbagImportOptions& o_;
  std::string path_;
  RunWriter* writer_;
  std::string staging_;
  std::array<std::string, 3> joints_;
  std::map<uint64_t, ImageU16> amplitude_;  // by header stamp (ns)
  std::map<std::string, size_t> counts_;
  StampCheck depth_stamps_, color_stamps_, joint_stamps_, odometry_stamps_, gt_stamps_;
  RosbagImportResult result_;
};

}  // namespace

bool RosbagSupported() { return true; }

RosbagImportResult ImportRosbag(const std::string& bag_path, const std::string& dst_dir,
                                const RosbagImportOptions& options) {
  if (!fs::is_regular_file(bag_path)) throw InputError(bag_path, 0, "no such bag file");
  CheckRosbagRecords(bag_path);  // librosbag trusts the lengths and offsets a bag announces
  try {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
    const Topics topics = ListTopics(bag);
    const TopicPlan plan = FindTopics(bag, topics, options, bag_path);
    RunConfig config = MakeConfig(bag, topics, plan, options, bag_path);
    if (options.depth_scale_per_m > 0.0) {
      config.tof.depth_scale_per_m = options.depth_scale_per_m;
    } else if (plan.depth_encoding == "32FC1") {
      config.tof.depth_scale_per_m = 5000.0;
    }
    StagingDir staging(dst_dir, StagingDir::Existing::kRefuse);
    RunWriter writer(staging.path(), config);
    if (!options.landmarks_yaml.empty())
      writer.SetLandmarks(LoadLandmarkMap(options.landmarks_yaml));
    const RosbagImportResult result =
        MessageReader(bag, plan, config, options, bag_path, &writer, staging.path()).Read();
    if (result.depth_frames == 0)
      throw InputError(bag_path, 0, "topic " + plan.depth + " has no messages");
    if (!plan.gt_tf_parent.empty() && result.groundtruth_poses == 0) {
      throw InputError(bag_path, 0,
                       "--groundtruth-tf: /tf has no transform " + plan.gt_tf_parent + " -> " +
                           plan.gt_tf_child);
    }
    writer.Close();
    staging.Commit();
    return result;
  } catch (const rosbag::BagException& e) {
    throw InputError(bag_path, 0, std::string("cannot read the bag: ") + e.what());
  } catch (const ros::Exception& e) {  // deserialization of a damaged message
    throw InputError(bag_path, 0, std::string("cannot decode a message: ") + e.what());
  }
}

}  // namespace tofslam

#endif  // TOFSLAM_HAVE_ROSBAG
