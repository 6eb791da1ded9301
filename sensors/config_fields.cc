#include "sensors/config_fields.h"

namespace tofslam {

std::string YamlFieldReader::Path(const std::string& key) const {
  return o_.prefix().empty() ? key : o_.prefix() + "." + key;
}

std::string YamlFieldReader::Message(const std::string& key, const std::string& error) const {
  const std::string path = Path(key);
  if (error.rfind(path + ".", 0) == 0 || error.rfind(key + ".", 0) == 0) return error;
  return path + ": " + error;
}

YAML::Node ConfigOverrideDocument(const std::string& key_value) {
  const size_t eq = key_value.find('=');
  const std::string where = "--set " + key_value;
  if (eq == std::string::npos || eq == 0) throw InputError(where, 0, "expected key.path=value");
  std::string path = key_value.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(key_value.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError(where, 0, "value: " + e.msg);
  }
  // Innermost key first: {c: value}, then {b: {c: value}}, ...
  while (true) {
    const size_t dot = path.rfind('.');
    const std::string key = path.substr(dot == std::string::npos ? 0 : dot + 1);
    if (key.empty()) throw InputError(where, 0, "empty key in '" + path + "'");
    YAML::Node map(YAML::NodeType::Map);
    map[key] = value;
    value = map;
    if (dot == std::string::npos) break;
    path = path.substr(0, dot);
  }
  return value;
}

}  // namespace tofslam
