#include "sensors/io/run_config_io.h"

#include "sensors/atomic_file.h"
#include "sensors/input_error.h"
#include "sensors/yaml_fields.h"

namespace tofslam {

namespace {

// A Validate() message starts with the field it is about ("fx_px and fy_px must be ..."): fail
// at that key's line (the section's line when the key is absent), never at line 0.
void FailAtField(const YamlObject& obj, const std::string& error) {
  const size_t end = error.find_first_of(" :");
  obj.Fail(error.substr(0, end), error);
}

void ReadIntrinsics(YamlObject obj, CameraIntrinsics* k) {
  obj.Get("width_px", &k->width_px);
  obj.Get("height_px", &k->height_px);
  obj.Get("fx_px", &k->fx_px);
  obj.Get("fy_px", &k->fy_px);
  obj.Get("cx_px", &k->cx_px);
  obj.Get("cy_px", &k->cy_px);
  obj.Get("distortion_k1_k2_p1_p2_k3", &k->distortion);
  obj.Finish();
  if (const std::string e = k->Validate(); !e.empty()) FailAtField(obj, e);
}

}  // namespace

void EmitIntrinsics(YAML::Emitter& out, const CameraIntrinsics& k) {
  out << YAML::BeginMap;
  out << YAML::Key << "width_px" << YAML::Value << k.width_px;
  out << YAML::Key << "height_px" << YAML::Value << k.height_px;
  out << YAML::Key << "fx_px" << YAML::Value << k.fx_px;
  out << YAML::Key << "fy_px" << YAML::Value << k.fy_px;
  out << YAML::Key << "cx_px" << YAML::Value << k.cx_px;
  out << YAML::Key << "cy_px" << YAML::Value << k.cy_px;
  out << YAML::Key << "distortion_k1_k2_p1_p2_k3" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double d : k.distortion) out << d;
  out << YAML::EndSeq << YAML::EndMap;
}

namespace {

GroundTruthFrame ReadGroundTruthFrame(YamlObject& root) {
  std::string gt_frame = "base";
  root.Get("groundtruth_frame", &gt_frame);
  if (gt_frame == "base") return GroundTruthFrame::kBase;
  if (gt_frame == "cam") return GroundTruthFrame::kCamera;
  root.Fail("groundtruth_frame", "expected 'base' or 'cam', got '" + gt_frame + "'");
}

void ReadTof(YamlObject tof, TofParameters* c) {
  if (!tof.Has("intrinsics")) tof.Fail("intrinsics", "missing key");
  ReadIntrinsics(tof.Child("intrinsics"), &c->intrinsics);
  tof.Get("modulation_frequency_hz", &c->modulation_frequency_hz);
  tof.Get("depth_scale_per_m", &c->depth_scale_per_m);
  tof.Get("amplitude_threshold", &c->amplitude_threshold);
  tof.Get("min_range_m", &c->min_range_m);
  tof.Get("max_range_m", &c->max_range_m);
  tof.Get("rate_hz", &c->rate_hz);
  tof.Finish();
  if (const std::string e = c->Validate(); !e.empty()) FailAtField(tof, e);
}

void ReadRgb(YamlObject rgb, ColorCameraParameters* c) {
  if (!rgb.Has("intrinsics")) rgb.Fail("intrinsics", "missing key");
  ReadIntrinsics(rgb.Child("intrinsics"), &c->intrinsics);
  rgb.Get("rate_hz", &c->rate_hz);
  rgb.Finish();
  if (const std::string e = c->Validate(); !e.empty()) FailAtField(rgb, e);
}

void ReadWheels(YamlObject w, WheelParameters* c) {
  std::string model = ToString(c->model);
  w.Get("model", &model);
  if (!ParseWheelModelType(model, &c->model)) {
    w.Fail("model", "expected 'differential' or 'ackermann', got '" + model + "'");
  }
  w.Get("ticks_per_revolution", &c->ticks_per_revolution);
  w.Get("left_wheel_radius_m", &c->left_wheel_radius_m);
  w.Get("right_wheel_radius_m", &c->right_wheel_radius_m);
  w.Get("track_width_m", &c->track_width_m);
  w.Get("wheelbase_m", &c->wheelbase_m);
  w.Get("rate_hz", &c->rate_hz);
  w.Get("noise_fraction", &c->noise_fraction);
  w.Get("steering_noise_rad", &c->steering_noise_rad);
  w.Get("counter_bits", &c->counter_bits);
  w.Get("max_wheel_speed_mps", &c->max_wheel_speed_mps);
  w.Finish();
  if (const std::string e = c->Validate(); !e.empty()) FailAtField(w, e);
}

}  // namespace

RunConfig LoadRunConfig(const std::string& path) {
  RunConfig c;
  YamlObject root(LoadYamlFile(path), path);
  root.Get("name", &c.name);
  c.groundtruth_frame = ReadGroundTruthFrame(root);
  if (!root.Has("tof")) throw InputError(path, 1, "tof: missing key (the depth camera section)");
  ReadTof(root.Child("tof"), &c.tof);
  c.has_rgb = root.Has("rgb");
  if (c.has_rgb) {
    ReadRgb(root.Child("rgb"), &c.rgb);
  } else {
    root.Child("rgb");
  }
  c.has_wheels = root.Has("wheels");
  if (c.has_wheels) {
    ReadWheels(root.Child("wheels"), &c.wheels);
  } else {
    root.Child("wheels");
  }
  root.Get("T_base_cam", &c.T_base_cam);
  root.Get("T_cam_rgb", &c.T_cam_rgb);
  root.Finish();
  const std::string err = c.Validate();
  if (!err.empty()) throw InputError(path, 1, err);
  return c;
}

std::string RunConfigToYaml(const RunConfig& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << c.name;
  out << YAML::Key << "groundtruth_frame" << YAML::Value
      << (c.groundtruth_frame == GroundTruthFrame::kBase ? "base" : "cam");
  out << YAML::Key << "tof" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "intrinsics" << YAML::Value;
  EmitIntrinsics(out, c.tof.intrinsics);
  out << YAML::Key << "modulation_frequency_hz" << YAML::Value << c.tof.modulation_frequency_hz;
  out << YAML::Key << "depth_scale_per_m" << YAML::Value << c.tof.depth_scale_per_m;
  out << YAML::Key << "amplitude_threshold" << YAML::Value << c.tof.amplitude_threshold;
  out << YAML::Key << "min_range_m" << YAML::Value << c.tof.min_range_m;
  out << YAML::Key << "max_range_m" << YAML::Value << c.tof.max_range_m;
  out << YAML::Key << "rate_hz" << YAML::Value << c.tof.rate_hz;
  out << YAML::EndMap;
  if (c.has_rgb) {
    out << YAML::Key << "rgb" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "intrinsics" << YAML::Value;
    EmitIntrinsics(out, c.rgb.intrinsics);
    out << YAML::Key << "rate_hz" << YAML::Value << c.rgb.rate_hz;
    out << YAML::EndMap;
  }
  if (c.has_wheels) {
    const WheelParameters& w = c.wheels;
    out << YAML::Key << "wheels" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "model" << YAML::Value << ToString(w.model);
    out << YAML::Key << "ticks_per_revolution" << YAML::Value << w.ticks_per_revolution;
    out << YAML::Key << "left_wheel_radius_m" << YAML::Value << w.left_wheel_radius_m;
    out << YAML::Key << "right_wheel_radius_m" << YAML::Value << w.right_wheel_radius_m;
    out << YAML::Key << "track_width_m" << YAML::Value << w.track_width_m;
    out << YAML::Key << "wheelbase_m" << YAML::Value << w.wheelbase_m;
    out << YAML::Key << "rate_hz" << YAML::Value << w.rate_hz;
    out << YAML::Key << "noise_fraction" << YAML::Value << w.noise_fraction;
    out << YAML::Key << "steering_noise_rad" << YAML::Value << w.steering_noise_rad;
    out << YAML::Key << "counter_bits" << YAML::Value << w.counter_bits;
    out << YAML::Key << "max_wheel_speed_mps" << YAML::Value << w.max_wheel_speed_mps;
    out << YAML::EndMap;
  }
  out << YAML::Key << "T_base_cam" << YAML::Value;
  EmitPose(out, c.T_base_cam);
  out << YAML::Key << "T_cam_rgb" << YAML::Value;
  EmitPose(out, c.T_cam_rgb);
  out << YAML::EndMap;
  return std::string("# tofslam run description (units in every key; see datasets/README.md)\n") +
         out.c_str() + "\n";
}

void SaveRunConfig(const std::string& path, const RunConfig& config) {
  WriteFileAtomic(path, RunConfigToYaml(config));
}

}  // namespace tofslam
