#include "sensors/landmark_map.h"

#include "sensors/atomic_file.h"
#include "sensors/input_error.h"
#include "sensors/yaml_fields.h"

namespace tofslam {

bool IsAprilTagFamilyName(const std::string& name) {
  for (const char* f : kAprilTagFamilies) {
    if (name == f) return true;
  }
  return false;
}

LandmarkMap LoadLandmarkMap(const std::string& path) {
  LandmarkMap map;
  YAML::Node doc = LoadYamlFile(path);
  YamlObject root(doc, path);
  root.Get("family", &map.family);
  if (!IsAprilTagFamilyName(map.family)) {
    std::string known;
    for (const char* f : kAprilTagFamilies) known += (known.empty() ? "" : ", ") + std::string(f);
    root.Fail("family", "unknown tag family '" + map.family + "' (libapriltag has " + known + ")");
  }
  if (root.Has("tags")) {
    const YAML::Node tags = root.node()["tags"];
    if (!tags.IsSequence()) root.Fail("tags", "expected a list of tags");
    int index = 0;
    for (const YAML::Node& t : tags) {
      YamlObject tag(t, path, "tags[" + std::to_string(index++) + "]");
      Landmark lm;
      if (!tag.Has("id")) throw InputError(path, t.Mark().line + 1, "tag without 'id'");
      tag.Get("id", &lm.id);
      if (lm.id < 0) tag.Fail("id", "tag ids are >= 0, got " + std::to_string(lm.id));
      tag.Get("size_m", &lm.size_m);
      if (!(lm.size_m > 0) || lm.size_m > 100.0) tag.Fail("size_m", "must be in (0, 100] m");
      if (!tag.Has("T_world_tag")) tag.Fail("T_world_tag", "missing key");
      tag.Get("T_world_tag", &lm.T_world_tag);
      tag.Finish();
      if (map.tags.count(lm.id)) tag.Fail("id", "duplicate tag id " + std::to_string(lm.id));
      map.tags[lm.id] = lm;
    }
  }
  root.MarkUsed("tags");
  root.Finish();
  return map;
}

std::string LandmarkMapToYaml(const LandmarkMap& map) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "family" << YAML::Value << map.family;
  out << YAML::Key << "tags" << YAML::Value << YAML::BeginSeq;
  for (const auto& [id, lm] : map.tags) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << id;
    out << YAML::Key << "size_m" << YAML::Value << lm.size_m;
    out << YAML::Key << "T_world_tag" << YAML::Value;
    EmitPose(out, lm.T_world_tag);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string("# known landmarks: tag family; per tag id, edge size, pose in the world\n") +
         out.c_str() + "\n";
}

void SaveLandmarkMap(const std::string& path, const LandmarkMap& map) {
  WriteFileAtomic(path, LandmarkMapToYaml(map));
}

}  // namespace tofslam
