#include "sensors/yaml_fields.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sensors/input_error.h"

namespace tofslam {

YAML::Node LoadYamlFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, 0, "is a directory, expected a YAML file");
  }
  std::ifstream probe(path);
  if (!probe) throw InputError(path, 0, "cannot open file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
}

YamlObject::YamlObject(const YAML::Node& node, std::string file, std::string prefix)
    : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {
  const std::string where = prefix_.empty() ? std::string("document") : prefix_;
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw InputError(file_, node_.Mark().line + 1, where + ": expected a map of key: value");
  }
  if (!node_ || !node_.IsMap()) return;
  // yaml-cpp keeps duplicate keys (and lookups return the first): a silent accept, so refuse.
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar()) {
      throw InputError(file_, it->first.Mark().line + 1,
                       where + ": a key must be a plain name, not a list or a map");
    }
    if (!seen.insert(it->first.Scalar()).second) {
      throw InputError(file_, it->first.Mark().line + 1,
                       Path(it->first.Scalar()) + ": duplicate key");
    }
  }
}

std::string YamlObject::Path(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

bool YamlObject::Has(const std::string& key) const {
  return node_ && node_.IsMap() && node_[key] && !node_[key].IsNull();
}

int YamlObject::LineOf(const std::string& key) const {
  if (node_ && node_.IsMap()) {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (it->first.IsScalar() && it->first.Scalar() == key) return it->first.Mark().line + 1;
    }
    return node_.Mark().line + 1;
  }
  return 0;
}

void YamlObject::Fail(const std::string& key, const std::string& what) const {
  throw InputError(file_, LineOf(key), Path(key) + ": " + what);
}

void YamlObject::Get(const std::string& key, double* value) {
  used_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) Fail(key, "expected a number");
  if (!std::isfinite(v)) Fail(key, "value is not finite");
  *value = v;
}

void YamlObject::Get(const std::string& key, int* value) {
  used_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) Fail(key, "expected an integer");
  *value = v;
}

void YamlObject::Get(const std::string& key, bool* value) {
  used_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) Fail(key, "expected true or false");
  *value = v;
}

void YamlObject::Get(const std::string& key, std::string* value) {
  used_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) Fail(key, "expected a string");
  *value = n.Scalar();
}

void YamlObject::Get(const std::string& key, std::vector<double>* value) {
  used_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) Fail(key, "expected a list of numbers");
  std::vector<double> out;
  for (const YAML::Node& e : n) {
    double v = 0;
    if (!e.IsScalar() || !YAML::convert<double>::decode(e, v) || !std::isfinite(v)) {
      Fail(key, "expected a list of finite numbers");
    }
    out.push_back(v);
  }
  *value = out;
}

void YamlObject::Get(const std::string& key, Eigen::Isometry3d* value) {
  used_.insert(key);
  if (!Has(key)) return;
  YamlObject pose(node_[key], file_, Path(key));
  std::array<double, 3> t{0, 0, 0};
  std::array<double, 4> q{0, 0, 0, 1};
  if (!pose.Has("translation_m")) pose.Fail("translation_m", "missing key");
  if (!pose.Has("quaternion_xyzw")) pose.Fail("quaternion_xyzw", "missing key");
  pose.Get("translation_m", &t);
  pose.Get("quaternion_xyzw", &q);
  pose.Finish();
  Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  const double norm = quat.norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "quaternion has norm %.6f, expected 1", norm);
    pose.Fail("quaternion_xyzw", buf);
  }
  value->setIdentity();
  value->linear() = quat.normalized().toRotationMatrix();
  value->translation() = Eigen::Vector3d(t[0], t[1], t[2]);
}

YamlObject YamlObject::Child(const std::string& key) {
  used_.insert(key);
  if (!Has(key)) return YamlObject(YAML::Node(), file_, Path(key));
  return YamlObject(node_[key], file_, Path(key));
}

const YAML::Node& YamlObject::List(const std::string& key, YAML::Node* holder) {
  used_.insert(key);
  *holder = Has(key) ? node_[key] : YAML::Node(YAML::NodeType::Sequence);
  if (!holder->IsSequence()) Fail(key, "expected a list");
  return *holder;
}

void YamlObject::Finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (!used_.count(key)) {
      std::string known;
      for (const std::string& k : used_) known += (known.empty() ? "" : ", ") + k;
      throw InputError(file_, it->first.Mark().line + 1,
                       Path(key) + ": unknown key (known keys: " + known + ")");
    }
  }
}

void EmitPose(YAML::Emitter& out, const Eigen::Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "translation_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << T.translation().x() << T.translation().y() << T.translation().z() << YAML::EndSeq;
  out << YAML::Key << "quaternion_xyzw" << YAML::Value << YAML::Flow << YAML::BeginSeq << q.x()
      << q.y() << q.z() << q.w() << YAML::EndSeq;
  out << YAML::EndMap;
}

}  // namespace tofslam
