#include "sensors/sim/sim_truth.h"

#include "sensors/atomic_file.h"
#include "sensors/input_error.h"
#include "sensors/yaml_fields.h"

namespace tofslam::sim {

SimTruth LoadSimTruth(const std::string& path) {
  SimTruth t;
  YamlObject root(LoadYamlFile(path), path);
  root.Get("scenario", &t.scenario);
  root.Get("seed", &t.seed);
  {
    YamlObject w = root.Child("wheels");
    std::string model = ToString(t.wheels.model);
    w.Get("model", &model);
    if (!ParseWheelModelType(model, &t.wheels.model)) w.Fail("model", "unknown model");
    w.Get("ticks_per_revolution", &t.wheels.ticks_per_revolution);
    w.Get("left_wheel_radius_m", &t.wheels.left_wheel_radius_m);
    w.Get("right_wheel_radius_m", &t.wheels.right_wheel_radius_m);
    w.Get("track_width_m", &t.wheels.track_width_m);
    w.Get("wheelbase_m", &t.wheels.wheelbase_m);
    w.Get("rate_hz", &t.wheels.rate_hz);
    w.Get("steering_bias_rad", &t.steering_bias_rad);
    w.Get("slip_noise_m_per_sqrt_m", &t.slip_noise_m_per_sqrt_m);
    w.Finish();
    const std::string e = t.wheels.Validate();
    if (!e.empty()) throw InputError(path, root.LineOf("wheels"), "wheels: " + e);
  }
  root.Get("T_base_cam", &t.T_base_cam);
  root.Get("T_cam_rgb", &t.T_cam_rgb);
  if (root.Has("chessboard")) {
    YamlObject c = root.Child("chessboard");
    t.has_chessboard = true;
    c.Get("inner_cols", &t.chessboard_inner_cols);
    c.Get("inner_rows", &t.chessboard_inner_rows);
    c.Get("square_m", &t.chessboard_square_m);
    c.Finish();
  } else {
    root.Child("chessboard");
  }
  YAML::Node holder;
  int i = 0;
  for (const YAML::Node& n : root.List("tags", &holder)) {
    YamlObject g(n, path, "tags[" + std::to_string(i++) + "]");
    TagTruth tag;
    g.Get("id", &tag.id);
    tag.rendered_id = tag.id;
    g.Get("rendered_id", &tag.rendered_id);
    g.Get("size_m", &tag.size_m);
    if (!g.Has("T_world_tag")) g.Fail("T_world_tag", "missing key");
    g.Get("T_world_tag", &tag.T_world_tag);
    tag.T_world_tag_mapped = tag.T_world_tag;
    g.Get("T_world_tag_mapped", &tag.T_world_tag_mapped);
    g.Finish();
    t.tags.push_back(tag);
  }
  {
    YamlObject f = root.Child("faults");
    t.slip_bursts = ReadSlipBursts(f);
    t.depth_gaps = ReadDepthGaps(f);
    t.kidnaps = ReadKidnaps(f);
    f.Finish();
  }
  root.Finish();
  return t;
}

namespace {

void EmitWheels(const SimTruth& t, YAML::Emitter& out) {
  out << YAML::Key << "wheels" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << ToString(t.wheels.model);
  out << YAML::Key << "ticks_per_revolution" << YAML::Value << t.wheels.ticks_per_revolution;
  out << YAML::Key << "left_wheel_radius_m" << YAML::Value << t.wheels.left_wheel_radius_m;
  out << YAML::Key << "right_wheel_radius_m" << YAML::Value << t.wheels.right_wheel_radius_m;
  out << YAML::Key << "track_width_m" << YAML::Value << t.wheels.track_width_m;
  out << YAML::Key << "wheelbase_m" << YAML::Value << t.wheels.wheelbase_m;
  out << YAML::Key << "rate_hz" << YAML::Value << t.wheels.rate_hz;
  out << YAML::Key << "steering_bias_rad" << YAML::Value << t.steering_bias_rad;
  out << YAML::Key << "slip_noise_m_per_sqrt_m" << YAML::Value << t.slip_noise_m_per_sqrt_m;
  out << YAML::EndMap;
}

void EmitChessboard(const SimTruth& t, YAML::Emitter& out) {
  out << YAML::Key << "chessboard" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "inner_cols" << YAML::Value << t.chessboard_inner_cols;
  out << YAML::Key << "inner_rows" << YAML::Value << t.chessboard_inner_rows;
  out << YAML::Key << "square_m" << YAML::Value << t.chessboard_square_m;
  out << YAML::EndMap;
}

void EmitTags(const SimTruth& t, YAML::Emitter& out) {
  out << YAML::Key << "tags" << YAML::Value << YAML::BeginSeq;
  for (const TagTruth& tag : t.tags) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << tag.id;
    out << YAML::Key << "rendered_id" << YAML::Value << tag.rendered_id;
    out << YAML::Key << "size_m" << YAML::Value << tag.size_m;
    out << YAML::Key << "T_world_tag" << YAML::Value;
    EmitPose(out, tag.T_world_tag);
    out << YAML::Key << "T_world_tag_mapped" << YAML::Value;
    EmitPose(out, tag.T_world_tag_mapped);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void EmitFaults(const SimTruth& t, YAML::Emitter& out) {
  out << YAML::Key << "faults" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "slip_bursts" << YAML::Value << YAML::BeginSeq;
  for (const SlipBurst& s : t.slip_bursts) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "start_s" << YAML::Value << s.start_s
        << YAML::Key << "duration_s" << YAML::Value << s.duration_s << YAML::Key << "fraction"
        << YAML::Value << s.fraction << YAML::Key << "left" << YAML::Value << s.left << YAML::Key
        << "right" << YAML::Value << s.right << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "depth_gaps" << YAML::Value << YAML::BeginSeq;
  for (const DepthGap& g : t.depth_gaps) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "start_s" << YAML::Value << g.start_s
        << YAML::Key << "duration_s" << YAML::Value << g.duration_s << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "kidnaps" << YAML::Value << YAML::BeginSeq;
  for (const Kidnap& k : t.kidnaps) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "start_s" << YAML::Value << k.start_s
        << YAML::Key << "duration_s" << YAML::Value << k.duration_s << YAML::Key << "distance_m"
        << YAML::Value << k.distance_m << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

}  // namespace

std::string SimTruthToYaml(const SimTruth& t) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "scenario" << YAML::Value << t.scenario;
  out << YAML::Key << "seed" << YAML::Value << t.seed;
  EmitWheels(t, out);
  out << YAML::Key << "T_base_cam" << YAML::Value;
  EmitPose(out, t.T_base_cam);
  out << YAML::Key << "T_cam_rgb" << YAML::Value;
  EmitPose(out, t.T_cam_rgb);
  if (t.has_chessboard) EmitChessboard(t, out);
  EmitTags(t, out);
  EmitFaults(t, out);
  out << YAML::EndMap;
  return std::string(
             "# tofslam simulator ground truth (true calibration, true tag poses, faults).\n"
             "# Tag frame as AprilTag's estimate_tag_pose: origin at the centre, x right, y down,\n"
             "# z into the tag. size_m = edge of the black square.\n") +
         out.c_str() + "\n";
}

void SaveSimTruth(const std::string& path, const SimTruth& truth) {
  WriteFileAtomic(path, SimTruthToYaml(truth));
}

}  // namespace tofslam::sim
