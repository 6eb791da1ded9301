#include "sensors/config_fields.h"

#include <vector>

namespace tofslam {

std::string YamlFieldReader::Path(const std::string& key) const {
  return o_.prefix().empty() ? key : o_.prefix() + "." + key;
}

void YamlFieldReader::ThrowInvalid(const std::string& key, YamlObject& section,
                                   const std::string& error) const {
  const std::string path = Path(key);
  // The error relative to the section: validators write "field: ...", some "key.field ...".
  std::string rel = error;
  if (rel.rfind(path + ".", 0) == 0) {
    rel = rel.substr(path.size() + 1);
  } else if (rel.rfind(key + ".", 0) == 0) {
    rel = rel.substr(key.size() + 1);
  }
  const std::string field = rel.substr(0, rel.find_first_of(": "));
  // Descend the dotted field through the section's nested maps to its own line (a chain, not
  // assignment: assigning a YAML::Node writes into the document).
  std::vector<YamlObject> chain{section};
  std::string rest = field;
  for (size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1)) {
    const std::string part = rest.substr(0, dot);
    if (!chain.back().Has(part)) break;
    chain.push_back(chain.back().Child(part));
  }
  if (!field.empty() && rest.find('.') == std::string::npos && chain.back().Has(rest)) {
    throw InputError(o_.file(), chain.back().LineOf(rest), path + "." + rel);
  }
  throw InputError(o_.file(), o_.LineOf(key), path + ": " + error);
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
