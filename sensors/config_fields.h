// One field list per config struct. Each struct's list is a function template
//   template <class V> void VisitFields(V& v, Config& c) { v.Field("key_m", c.key_m); ... }
// next to the struct's folder (frontend/frontend_config_fields.h, ...), and every use of the
// fields goes through it: the strict YAML reader below, the report's JSON
// (apps/pipeline/config_json.h) and `--set key.path=value` (a one-key YAML document read by the
// same reader). Visitors provide Field(key, value), Enum(key, value, names) and
// Section(key, struct); a section whose struct has Validate() is validated where it is read, so
// a bad value is reported with the file and line of its section.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <type_traits>
#include <utility>

#include "sensors/input_error.h"
#include "sensors/yaml_fields.h"

namespace tofslam {

template <class E>
using EnumNames = std::initializer_list<std::pair<const char*, E>>;

template <class E>
const char* EnumName(E value, EnumNames<E> names) {
  for (const auto& [n, v] : names) {
    if (v == value) return n;
  }
  return "?";
}

namespace config_detail {
template <class T, class = void>
struct HasValidate : std::false_type {};
template <class T>
struct HasValidate<T, std::void_t<decltype(std::declval<const T&>().Validate())>> : std::true_type {
};
}  // namespace config_detail

// Reads a YAML map onto a struct through its field list: a missing key keeps the default, an
// unknown key, a wrong type or an invalid section is an InputError naming file, line and key.
class YamlFieldReader {
 public:
  explicit YamlFieldReader(YamlObject& object) : o_(object) {}

  template <class T>
  void Field(const char* key, T& value) {
    if constexpr (std::is_same_v<T, uint32_t>) {
      int v = static_cast<int>(value);
      o_.Get(key, &v);
      if (v < 0) o_.Fail(key, "must be >= 0");
      value = static_cast<uint32_t>(v);
    } else {
      o_.Get(key, &value);
    }
  }
  template <class E>
  void Enum(const char* key, E& value, EnumNames<E> names) {
    if (!o_.Has(key)) {
      o_.MarkUsed(key);
      return;
    }
    std::string s;
    o_.Get(key, &s);
    std::string known;
    for (const auto& [n, v] : names) {
      if (s == n) {
        value = v;
        return;
      }
      known += (known.empty() ? "" : ", ") + std::string(n);
    }
    o_.Fail(key, "expected one of " + known + ", got '" + s + "'");
  }
  template <class S>
  void Section(const char* key, S& section) {
    const bool present = o_.Has(key);
    YamlObject child = o_.Child(key);
    YamlFieldReader reader(child);
    VisitFields(reader, section);
    child.Finish();
    if constexpr (config_detail::HasValidate<S>::value) {
      const std::string e = section.Validate();
      if (present && !e.empty()) ThrowInvalid(key, child, e);
    }
  }

 private:
  std::string Path(const std::string& key) const;
  // A section's Validate() error at the line of the field it names ("field: ..." or
  // "field.sub: ..."), else at the section's line; the message names the full path.
  [[noreturn]] void ThrowInvalid(const std::string& key, YamlObject& section,
                                 const std::string& error) const;
  YamlObject& o_;
};

// Reads a whole YAML file onto `config` through its field list (YamlFieldReader).
template <class Config>
void ReadConfigFile(const std::string& path, Config* config) {
  YamlObject root(LoadYamlFile(path), path);
  YamlFieldReader reader(root);
  VisitFields(reader, *config);
  root.Finish();
}

// The YAML document of one `key.path=value` (InputError when it has no '=' or an empty key).
YAML::Node ConfigOverrideDocument(const std::string& key_value);

// `--set a.b.c=value`: the one-key document {a: {b: {c: value}}} read onto `config` by the same
// reader (value in YAML syntax: 0.5, true, huber, [1, 2]). Errors name "--set a.b.c=value".
template <class Config>
void ApplyConfigOverride(const std::string& key_value, Config* config) {
  YamlObject root(ConfigOverrideDocument(key_value), "--set " + key_value);
  YamlFieldReader reader(root);
  VisitFields(reader, *config);
  root.Finish();
}

}  // namespace tofslam
