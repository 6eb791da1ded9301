// Strict YAML-to-struct mapping. A missing key keeps the struct's default; an unknown (or
// mistyped) key, a value of the wrong type or a non-unit quaternion is an InputError that names
// the file, the line and the field ("run.yaml:7: tof.intrinsics.fxx: unknown key").
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <array>
#include <set>
#include <string>
#include <vector>

namespace tofslam {

// Loads a YAML file; parse errors become InputError with the line.
YAML::Node LoadYamlFile(const std::string& path);

class YamlObject {
 public:
  // `node` must be a map (or null, meaning "all defaults"); `prefix` is its dotted path.
  YamlObject(const YAML::Node& node, std::string file, std::string prefix = "");

  bool Has(const std::string& key) const;
  // Each Get leaves *value unchanged when the key is absent.
  void Get(const std::string& key, double* value);
  void Get(const std::string& key, int* value);
  void Get(const std::string& key, bool* value);
  void Get(const std::string& key, std::string* value);
  void Get(const std::string& key, std::vector<double>* value);
  template <size_t N>
  void Get(const std::string& key, std::array<double, N>* value) {
    if (!Has(key)) return;
    std::vector<double> v;
    Get(key, &v);
    if (v.size() != N) Fail(key, "expected a list of " + std::to_string(N) + " numbers");
    for (size_t i = 0; i < N; ++i) (*value)[i] = v[i];
  }
  // A pose written as {translation_m: [x, y, z], quaternion_xyzw: [qx, qy, qz, qw]}.
  void Get(const std::string& key, Eigen::Isometry3d* value);
  // A nested map.
  YamlObject Child(const std::string& key);
  // A list (an empty one when the key is absent; a clear error when it is not a list); the node
  // is kept in *holder, which must outlive the loop over it.
  const YAML::Node& List(const std::string& key, YAML::Node* holder);
  // Declares a key as handled by the caller (read through node()).
  void MarkUsed(const std::string& key) { used_.insert(key); }
  // Throws for every key that no Get/Child asked for.
  void Finish() const;

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  int LineOf(const std::string& key) const;
  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }
  const std::string& prefix() const { return prefix_; }

 private:
  std::string Path(const std::string& key) const;
  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
};

// Emits a pose in the form Get(key, Isometry3d*) reads.
void EmitPose(YAML::Emitter& out, const Eigen::Isometry3d& T);

}  // namespace tofslam
