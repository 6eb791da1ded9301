#include "sensors/sim/scenario.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "sensors/input_error.h"
#include "sensors/sim/scene_builder.h"
#include "sensors/sim/sim_random.h"
#include "sensors/sim/tag_bitmaps.h"
#include "sensors/yaml_fields.h"

namespace tofslam::sim {

namespace fs = std::filesystem;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d Vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
Eigen::Vector2d Vec2(const std::array<double, 2>& a) { return {a[0], a[1]}; }

// A pose as {translation_m, quaternion_xyzw}, {xyz_m, rpy_deg} or, for camera mounts,
// {xyz_m, look_yaw_deg, pitch_down_deg, roll_deg}.
void ReadPose(YamlObject& parent, const std::string& key, Eigen::Isometry3d* T) {
  if (!parent.Has(key)) {
    parent.MarkUsed(key);
    return;
  }
  YamlObject p = parent.Child(key);
  if (p.Has("translation_m")) {
    parent.Get(key, T);
    return;
  }
  std::array<double, 3> xyz{0, 0, 0}, rpy{0, 0, 0};
  p.Get("xyz_m", &xyz);
  if (p.Has("look_yaw_deg") || p.Has("pitch_down_deg")) {
    double yaw = 0, pitch = 0, roll = 0;
    p.Get("look_yaw_deg", &yaw);
    p.Get("pitch_down_deg", &pitch);
    p.Get("roll_deg", &roll);
    p.Finish();
    *T = CameraMount(Vec3(xyz), yaw * kDeg, pitch * kDeg, roll * kDeg);
    return;
  }
  p.Get("rpy_deg", &rpy);
  p.Finish();
  *T = PoseFromXyzRpy(Vec3(xyz), Vec3(rpy) * kDeg);
}

TextureType ParseTexture(YamlObject& m, const std::string& name) {
  static const std::map<std::string, TextureType> kinds = {
      {"plain", TextureType::kPlain},   {"noise", TextureType::kNoise},
      {"bricks", TextureType::kBricks}, {"stripes", TextureType::kStripes},
      {"poster", TextureType::kPoster}, {"checker", TextureType::kChecker},
      {"tiles", TextureType::kTiles}};
  auto it = kinds.find(name);
  if (it == kinds.end()) {
    m.Fail("texture", "unknown texture '" + name +
                          "' (plain, noise, bricks, stripes, poster, checker, tiles)");
  }
  return it->second;
}

std::map<std::string, Material> ReadMaterials(YamlObject& w) {
  std::map<std::string, Material> materials;
  YamlObject ms = w.Child("materials");
  if (!ms.node() || !ms.node().IsMap()) return materials;
  for (auto it = ms.node().begin(); it != ms.node().end(); ++it) {
    const std::string name = it->first.as<std::string>();
    YamlObject m = ms.Child(name);
    Material mat;
    std::string tex = "plain";
    m.Get("texture", &tex);
    mat.texture = ParseTexture(m, tex);
    std::array<double, 3> a{0.8, 0.8, 0.8}, b{0.3, 0.3, 0.3};
    m.Get("color", &a);
    m.Get("color_b", &b);
    mat.color_a = Vec3(a).cast<float>();
    mat.color_b = Vec3(b).cast<float>();
    m.Get("scale_m", &mat.scale_m);
    if (!(mat.scale_m > 0)) m.Fail("scale_m", "must be positive");
    m.Get("nir_reflectivity", &mat.nir_reflectivity);
    m.Finish();
    materials[name] = mat;
  }
  return materials;
}

// The world's named materials. Each object gets its own copy of its material, with a layout seed
// from the world seed, the object's index and the scene's material count.
struct MaterialTable {
  std::map<std::string, Material> named;
  int world_seed = 1;
  int AddFor(YamlObject& o, const std::string& key, int object_index, Scene* scene) const {
    std::string name;
    o.Get(key, &name);
    auto it = named.find(name);
    if (it == named.end()) o.Fail(key, "unknown material '" + name + "'");
    Material m = it->second;
    m.layout_seed = HashInts(static_cast<uint64_t>(world_seed), static_cast<uint64_t>(object_index),
                             scene->materials.size());
    return scene->AddMaterial(m);
  }
};

void ReadWall(YamlObject& o, const std::string& file, const MaterialTable& materials, int index,
              Scene* scene) {
  std::array<double, 2> from{0, 0}, to{0, 0}, z{0, 2.5};
  o.Get("from_m", &from);
  o.Get("to_m", &to);
  o.Get("z_m", &z);
  const int mat = materials.AddFor(o, "material", index, scene);
  std::vector<WallOpening> openings;
  YAML::Node oh;
  int k = 0;
  for (const YAML::Node& on : o.List("openings", &oh)) {
    YamlObject op(
        on, file,
        "world.objects[" + std::to_string(index) + "].openings[" + std::to_string(k++) + "]");
    WallOpening wo;
    op.Get("at_m", &wo.at_m);
    op.Get("width_m", &wo.width_m);
    op.Get("height_m", &wo.height_m);
    op.Get("sill_m", &wo.sill_m);
    op.Get("depth_m", &wo.depth_m);
    wo.material = op.Has("material") ? materials.AddFor(op, "material", index, scene) : mat;
    op.MarkUsed("material");
    op.Finish();
    openings.push_back(wo);
  }
  AddWall(scene, Vec2(from), Vec2(to), z[0], z[1], mat, openings);
}

// One entry of world.objects: a wall (with openings), a box, a horizontal rectangle or a quad.
void ReadObject(YamlObject& o, const std::string& file, const MaterialTable& materials, int index,
                Scene* scene) {
  std::string type;
  o.Get("type", &type);
  if (type == "wall") {
    ReadWall(o, file, materials, index, scene);
  } else if (type == "box") {
    std::array<double, 3> lo{0, 0, 0}, hi{1, 1, 1};
    double yaw = 0;
    o.Get("min_m", &lo);
    o.Get("max_m", &hi);
    o.Get("yaw_deg", &yaw);
    AddBox(scene, Vec3(lo), Vec3(hi), yaw * kDeg, materials.AddFor(o, "material", index, scene));
  } else if (type == "horizontal") {
    std::array<double, 2> lo{0, 0}, hi{1, 1};
    double z = 0;
    o.Get("min_m", &lo);
    o.Get("max_m", &hi);
    o.Get("z_m", &z);
    AddHorizontal(scene, Vec2(lo), Vec2(hi), z, materials.AddFor(o, "material", index, scene));
  } else if (type == "quad") {
    std::array<double, 3> origin{0, 0, 0}, eu{1, 0, 0}, ev{0, 1, 0};
    o.Get("origin_m", &origin);
    o.Get("edge_u_m", &eu);
    o.Get("edge_v_m", &ev);
    Quad q;
    q.origin = Vec3(origin);
    q.edge_u = Vec3(eu);
    q.edge_v = Vec3(ev);
    q.material = materials.AddFor(o, "material", index, scene);
    scene->quads.push_back(q);
  } else {
    o.Fail("type", "unknown object type '" + type + "' (wall, box, horizontal, quad)");
  }
  o.Finish();
}

void ReadTags(YamlObject& w, const std::string& file, Scene* scene) {
  YAML::Node holder;
  int index = 0;
  for (const YAML::Node& n : w.List("tags", &holder)) {
    YamlObject t(n, file, "world.tags[" + std::to_string(index++) + "]");
    SceneTag tag;
    if (!t.Has("id")) t.Fail("id", "missing key");
    t.Get("id", &tag.id);
    if (tag.id < 0 || tag.id >= Tag36h11Count()) t.Fail("id", "not a tag36h11 id");
    tag.rendered_id = tag.id;
    t.Get("size_m", &tag.size_m);
    if (!(tag.size_m > 0)) t.Fail("size_m", "must be positive");
    if (t.Has("T_world_tag")) {
      t.Get("T_world_tag", &tag.T_world_tag);
    } else {
      std::array<double, 3> c{0, 0, 0};
      double facing = 0;
      if (!t.Has("center_m")) t.Fail("center_m", "missing key (or give T_world_tag)");
      t.Get("center_m", &c);
      t.Get("facing_deg", &facing);
      tag.T_world_tag.setIdentity();
      tag.T_world_tag.linear() = FacingRotation(facing * kDeg);
      tag.T_world_tag.translation() = Vec3(c);
    }
    t.MarkUsed("T_world_tag");
    t.Finish();
    for (const SceneTag& other : scene->tags) {
      if (other.id == tag.id) t.Fail("id", "duplicate tag id " + std::to_string(tag.id));
    }
    tag.T_world_tag_mapped = tag.T_world_tag;
    scene->tags.push_back(tag);
  }
}

// A chessboard pose: centre, facing (about z), tilt (about the board's x), roll (about its
// normal); T_world_object is the board's corner.
Eigen::Isometry3d ReadChessboardPose(YamlObject& p, double bw, double bh) {
  std::array<double, 3> c{0, 0, 1};
  double facing = 0, tilt = 0, roll = 0;
  p.Get("center_m", &c);
  p.Get("facing_deg", &facing);
  p.Get("tilt_deg", &tilt);
  p.Get("roll_deg", &roll);
  p.Finish();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = FacingRotation(facing * kDeg) *
               Eigen::AngleAxisd(tilt * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix() *
               Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(c);
  return T * Eigen::Translation3d(-0.5 * bw, -0.5 * bh, 0.0);
}

void ReadChessboard(YamlObject& cb, const std::string& file, Scene* scene) {
  std::array<double, 2> corners{5, 4};
  double square = 0.08, margin = 0.04, period = 1.0, hold = 0.6;
  cb.Get("inner_corners", &corners);
  cb.Get("square_m", &square);
  cb.Get("margin_m", &margin);
  cb.Get("period_s", &period);
  cb.Get("hold_s", &hold);
  if (!(square > 0) || corners[0] < 2 || corners[1] < 2) cb.Fail("square_m", "bad board size");
  if (!(period > 0) || hold < 0 || hold > period) cb.Fail("hold_s", "need 0 <= hold_s <= period_s");
  const int cols = static_cast<int>(corners[0]), rows = static_cast<int>(corners[1]);
  const double bw = (cols + 1) * square + 2 * margin, bh = (rows + 1) * square + 2 * margin;
  Mover mover;
  YAML::Node ph;
  int k = 0;
  for (const YAML::Node& pn : cb.List("poses", &ph)) {
    YamlObject p(pn, file, "world.chessboard.poses[" + std::to_string(k) + "]");
    const Eigen::Isometry3d T = ReadChessboardPose(p, bw, bh);
    mover.key_stamps_s.push_back(k * period);  // held for hold_s, then moved to the next
    mover.T_world_object.push_back(T);
    mover.key_stamps_s.push_back(k * period + hold);
    mover.T_world_object.push_back(T);
    ++k;
  }
  if (k == 0) cb.Fail("poses", "the chessboard needs at least one pose");
  cb.Finish();
  AddChessboardMover(scene, cols, rows, square, margin, mover);
}

void ReadWorld(YamlObject w, const std::string& file, Scenario* sc) {
  MaterialTable materials;
  w.Get("world_seed", &materials.world_seed);
  materials.named = ReadMaterials(w);
  YAML::Node holder;
  int index = 0;
  for (const YAML::Node& n : w.List("objects", &holder)) {
    YamlObject o(n, file, "world.objects[" + std::to_string(index) + "]");
    ReadObject(o, file, materials, index++, &sc->scene);
  }
  ReadTags(w, file, &sc->scene);
  if (w.Has("chessboard")) {
    YamlObject cb = w.Child("chessboard");
    ReadChessboard(cb, file, &sc->scene);
  } else {
    w.Child("chessboard");
  }
  w.Finish();
}

void ReadWheels(YamlObject& o, WheelParameters* w) {
  o.Get("left_wheel_radius_m", &w->left_wheel_radius_m);
  o.Get("right_wheel_radius_m", &w->right_wheel_radius_m);
  o.Get("track_width_m", &w->track_width_m);
  o.Get("wheelbase_m", &w->wheelbase_m);
  o.Finish();
}

void ReadRobot(YamlObject r, Scenario* sc) {
  WheelParameters base;
  base.wheelbase_m = 0.9;  // used only by the Ackermann model
  std::string model = "ackermann";
  r.Get("model", &model);
  if (!ParseWheelModelType(model, &base.model)) {
    r.Fail("model", "expected 'differential' or 'ackermann', got '" + model + "'");
  }
  r.Get("ticks_per_revolution", &base.ticks_per_revolution);
  r.Get("rate_hz", &base.rate_hz);
  r.Get("noise_fraction", &base.noise_fraction);
  r.Get("steering_noise_rad", &sc->wheels.steering_noise_rad);
  base.steering_noise_rad = std::max(sc->wheels.steering_noise_rad, 1e-4);
  r.Get("steering_bias_rad", &sc->wheels.steering_bias_rad);
  r.Get("slip_noise_m_per_sqrt_m", &sc->wheels.slip_noise_m_per_sqrt_m);
  sc->wheels_nominal = base;
  YamlObject nominal = r.Child("nominal");
  ReadWheels(nominal, &sc->wheels_nominal);
  sc->wheels.truth = sc->wheels_nominal;  // truth defaults to nominal
  YamlObject truth = r.Child("true");
  ReadWheels(truth, &sc->wheels.truth);
  r.Finish();
  for (const WheelParameters* w : {&sc->wheels_nominal, &sc->wheels.truth}) {
    const std::string e = w->Validate();
    if (!e.empty()) r.Fail("nominal", e);
  }
}

void ReadCamera(YamlObject& c, CameraIntrinsics* k, double* rate_hz, double default_hfov_deg) {
  int w = k->width_px, h = k->height_px;
  double hfov = default_hfov_deg;
  c.Get("width_px", &w);
  c.Get("height_px", &h);
  c.Get("hfov_deg", &hfov);
  c.Get("rate_hz", rate_hz);
  if (w <= 0 || h <= 0) c.Fail("width_px", "image size must be positive");
  if (!(hfov > 1 && hfov < 170)) c.Fail("hfov_deg", "must be in (1, 170)");
  const std::array<double, 5> dist = k->distortion;
  *k = IntrinsicsFromFov(w, h, hfov * kDeg);
  k->distortion = dist;
  c.Get("distortion_k1_k2_p1_p2_k3", &k->distortion);
}

}  // namespace

bool Faults::InDepthGap(double t) const {
  for (const DepthGap& g : depth_gaps) {
    if (t >= g.start_s && t < g.start_s + g.duration_s) return true;
  }
  return false;
}

CameraIntrinsics IntrinsicsFromFov(int w, int h, double hfov_rad) {
  CameraIntrinsics k;
  k.width_px = w;
  k.height_px = h;
  k.fx_px = k.fy_px = 0.5 * w / std::tan(0.5 * hfov_rad);
  k.cx_px = 0.5 * (w - 1);
  k.cy_px = 0.5 * (h - 1);
  return k;
}

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

Eigen::Isometry3d CameraMount(const Eigen::Vector3d& xyz, double look_yaw, double pitch_down,
                              double roll) {
  // Optical axes in a forward-looking body frame (x forward, y left, z up): z_cam = x, x_cam = -y,
  // y_cam = -z. Pitch about +y turns x down for positive angles.
  Eigen::Matrix3d R_body_opt;
  R_body_opt << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(look_yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_down, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix() *
               R_body_opt * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = xyz;
  return T;
}

std::string BundledScenarioDir() { return TOFSLAM_SCENARIO_DIR; }

std::string ResolveScenarioPath(const std::string& name) {
  if (fs::is_regular_file(name)) return name;
  const fs::path bundled = fs::path(BundledScenarioDir()) / (name + ".yaml");
  if (fs::is_regular_file(bundled)) return bundled.string();
  return "";
}

std::vector<SlipBurst> ReadSlipBursts(YamlObject& faults) {
  std::vector<SlipBurst> out;
  YAML::Node holder;
  for (const YAML::Node& n : faults.List("slip_bursts", &holder)) {
    YamlObject b(n, faults.file(), "faults.slip_bursts[" + std::to_string(out.size()) + "]");
    SlipBurst s;
    b.Get("start_s", &s.start_s);
    b.Get("duration_s", &s.duration_s);
    b.Get("fraction", &s.fraction);
    b.Get("left", &s.left);
    b.Get("right", &s.right);
    b.Finish();
    out.push_back(s);
  }
  return out;
}

std::vector<DepthGap> ReadDepthGaps(YamlObject& faults) {
  std::vector<DepthGap> out;
  YAML::Node holder;
  for (const YAML::Node& n : faults.List("depth_gaps", &holder)) {
    YamlObject g(n, faults.file(), "faults.depth_gaps[" + std::to_string(out.size()) + "]");
    DepthGap d;
    g.Get("start_s", &d.start_s);
    g.Get("duration_s", &d.duration_s);
    g.Finish();
    out.push_back(d);
  }
  return out;
}

std::vector<Kidnap> ReadKidnaps(YamlObject& faults) {
  std::vector<Kidnap> out;
  YAML::Node holder;
  for (const YAML::Node& n : faults.List("kidnaps", &holder)) {
    YamlObject g(n, faults.file(), "faults.kidnaps[" + std::to_string(out.size()) + "]");
    Kidnap k;
    g.Get("start_s", &k.start_s);
    g.Get("duration_s", &k.duration_s);
    g.Get("distance_m", &k.distance_m);
    const std::string e = k.Validate();
    if (!e.empty()) g.Fail(e.substr(0, e.find(':')), e.substr(e.find(':') + 2));
    g.Finish();
    out.push_back(k);
  }
  return out;
}

namespace {

PathConfig ReadPath(YamlObject p, const std::string& file) {
  PathConfig path;
  YAML::Node holder;
  int i = 0;
  for (const YAML::Node& n : p.List("waypoints_m", &holder)) {
    std::vector<double> xy;
    if (n.IsSequence()) {
      for (const YAML::Node& e : n) xy.push_back(e.as<double>(NAN));
    }
    if (xy.size() != 2 || !std::isfinite(xy[0]) || !std::isfinite(xy[1])) {
      throw InputError(file, n.Mark().line + 1,
                       "path.waypoints_m[" + std::to_string(i) + "]: expected [x, y]");
    }
    path.waypoints_m.emplace_back(xy[0], xy[1]);
    ++i;
  }
  p.Get("closed", &path.closed);
  p.Get("laps", &path.laps);
  p.Get("corner_radius_m", &path.corner_radius_m);
  p.Get("speed_mps", &path.speed_mps);
  p.Get("accel_mps2", &path.accel_mps2);
  p.Get("start_hold_s", &path.start_hold_s);
  p.Get("end_hold_s", &path.end_hold_s);
  double yaw_deg = 0;
  p.Get("yaw_deg", &yaw_deg);
  path.yaw_rad = yaw_deg * kDeg;
  const std::string e = path.Validate();
  if (!e.empty()) p.Fail(e.rfind("laps", 0) == 0 ? "laps" : "waypoints_m", e);
  p.Finish();
  return path;
}

// The ToF camera (default: the paper's 64x48 at 40 deg) and its simulation parameters.
void ReadTof(YamlObject t, Scenario* sc) {
  sc->tof.intrinsics = IntrinsicsFromFov(64, 48, 40 * kDeg);
  ReadCamera(t, &sc->tof.intrinsics, &sc->tof.rate_hz, 40.0);
  t.Get("modulation_frequency_hz", &sc->tof.modulation_frequency_hz);
  t.Get("amplitude_threshold", &sc->tof.amplitude_threshold);
  t.Get("min_range_m", &sc->tof.min_range_m);
  t.Get("max_range_m", &sc->tof.max_range_m);
  t.Get("supersample", &sc->tof_sim.supersample);
  t.Get("amplitude_at_1m", &sc->tof_sim.amplitude_at_1m);
  t.Get("depth_noise_at_ref_m", &sc->tof_sim.depth_noise_at_ref_m);
  t.Get("noise_exponent", &sc->tof_sim.noise_exponent);
  t.Get("amplitude_noise", &sc->tof_sim.amplitude_noise);
  for (const std::string& e : {sc->tof.Validate(), sc->tof_sim.Validate()}) {
    if (!e.empty()) t.Fail("rate_hz", e);
  }
  t.Finish();
}

// The colour camera (default: 640x480 at 60 deg, 10 Hz).
void ReadRgb(YamlObject c, Scenario* sc) {
  c.Get("enabled", &sc->has_rgb);
  sc->rgb.rate_hz = 10.0;
  sc->rgb.intrinsics = IntrinsicsFromFov(640, 480, 60 * kDeg);
  ReadCamera(c, &sc->rgb.intrinsics, &sc->rgb.rate_hz, 60.0);
  c.Get("noise_sigma", &sc->rgb_sim.noise_sigma);
  c.Get("ambient", &sc->rgb_sim.ambient);
  for (const std::string& e : {sc->rgb.Validate(), sc->rgb_sim.Validate()}) {
    if (!e.empty()) c.Fail("rate_hz", e);
  }
  c.Finish();
}

// The true mount and the nominal one the run's calibration states (default: equal); the colour
// camera's default offset is that of a measured PMD + colour rig.
void ReadMount(YamlObject m, Scenario* sc) {
  ReadPose(m, "T_base_cam", &sc->T_base_cam);
  sc->T_base_cam_nominal = sc->T_base_cam;
  ReadPose(m, "T_base_cam_nominal", &sc->T_base_cam_nominal);
  sc->T_cam_rgb = PoseFromXyzRpy(Eigen::Vector3d(0.01432, 0.06397, 0.07084),
                                 Eigen::Vector3d(0.05058, 0.07940, -0.01120) * kDeg);
  ReadPose(m, "T_cam_rgb", &sc->T_cam_rgb);
  sc->T_cam_rgb_nominal = sc->T_cam_rgb;
  ReadPose(m, "T_cam_rgb_nominal", &sc->T_cam_rgb_nominal);
  m.Finish();
}

Faults ReadFaults(YamlObject f, const std::string& file) {
  Faults faults;
  YAML::Node holder;
  int i = 0;
  faults.slip_bursts = ReadSlipBursts(f);
  faults.depth_gaps = ReadDepthGaps(f);
  faults.kidnaps = ReadKidnaps(f);
  for (const YAML::Node& n : f.List("moved_landmarks", &holder)) {
    YamlObject g(n, file, "faults.moved_landmarks[" + std::to_string(i++) + "]");
    MovedLandmark m;
    std::array<double, 3> off{0, 0, 0};
    g.Get("id", &m.id);
    g.Get("offset_m", &off);
    m.offset_m = Vec3(off);
    g.Finish();
    faults.moved_landmarks.push_back(m);
  }
  i = 0;
  for (const YAML::Node& n : f.List("misidentified_tags", &holder)) {
    YamlObject g(n, file, "faults.misidentified_tags[" + std::to_string(i++) + "]");
    MisidentifiedTag m;
    g.Get("id", &m.id);
    g.Get("rendered_id", &m.rendered_id);
    g.Finish();
    faults.misidentified_tags.push_back(m);
  }
  f.Finish();
  return faults;
}

}  // namespace

Scenario LoadScenario(const std::string& path) {
  Scenario sc;
  sc.file = path;
  YamlObject root(LoadYamlFile(path), path);
  root.Get("name", &sc.name);
  root.Get("duration_s", &sc.duration_s);
  if (!(sc.duration_s >= 0)) root.Fail("duration_s", "must be >= 0");
  if (!root.Has("world")) root.Fail("world", "missing key");
  ReadWorld(root.Child("world"), path, &sc);
  sc.path = ReadPath(root.Child("path"), path);
  ReadRobot(root.Child("robot"), &sc);
  ReadTof(root.Child("tof"), &sc);
  ReadRgb(root.Child("rgb"), &sc);
  ReadMount(root.Child("mount"), &sc);
  {
    YamlObject l = root.Child("landmarks");
    l.Get("survey_noise_m", &sc.survey_noise_m);
    l.Get("survey_noise_deg", &sc.survey_noise_deg);
    l.Finish();
  }
  sc.faults = ReadFaults(root.Child("faults"), path);
  root.Finish();
  return sc;
}

}  // namespace tofslam::sim
