// A config struct as JSON through its field list (sensors/config_fields.h): the same keys and
// nesting as its YAML file, so report.json's "config" can be read back with --config.
#pragma once

#include <nlohmann/json.hpp>

#include "sensors/config_fields.h"

namespace tofslam::pipeline {

class JsonFieldWriter {
 public:
  explicit JsonFieldWriter(nlohmann::json* out) : out_(out) {}
  template <class T>
  void Field(const char* key, T& value) {
    (*out_)[key] = value;
  }
  template <class E>
  void Enum(const char* key, E& value, EnumNames<E> names) {
    (*out_)[key] = EnumName(value, names);
  }
  template <class S>
  void Section(const char* key, S& section) {
    nlohmann::json sub = nlohmann::json::object();
    JsonFieldWriter writer(&sub);
    VisitFields(writer, section);
    (*out_)[key] = sub;
  }

 private:
  nlohmann::json* out_;
};

// The writer only reads the fields; the field lists take non-const references for the reader.
template <class Config>
nlohmann::json ConfigToJson(const Config& config) {
  nlohmann::json out = nlohmann::json::object();
  JsonFieldWriter writer(&out);
  VisitFields(writer, const_cast<Config&>(config));
  return out;
}

}  // namespace tofslam::pipeline
