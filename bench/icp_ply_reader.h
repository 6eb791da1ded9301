// Minimal PLY vertex reader for the ICP bench (binary little-endian or ASCII; x, y, z of the
// vertex element, other properties skipped). Throws std::runtime_error naming the file.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tofslam::bench {

inline std::vector<Eigen::Vector3f> ReadPlyVertices(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) throw std::runtime_error(path + ": not a PLY file");
  bool binary = false, in_vertex = false;
  size_t count = 0;
  struct Prop {
    std::string name;
    int size;
    std::string type;
  };
  std::vector<Prop> props;
  auto type_size = [&](const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" ||
        t == "float32")
      return 4;
    if (t == "double" || t == "float64") return 8;
    throw std::runtime_error(path + ": unsupported PLY type " + t);
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string w;
    ss >> w;
    if (w == "format") {
      std::string f;
      ss >> f;
      if (f == "binary_little_endian")
        binary = true;
      else if (f != "ascii")
        throw std::runtime_error(path + ": unsupported PLY format " + f);
    } else if (w == "element") {
      std::string name;
      ss >> name;
      in_vertex = name == "vertex";
      if (in_vertex)
        ss >> count;
      else if (count == 0)
        throw std::runtime_error(path + ": vertex must be the first element");
    } else if (w == "property" && in_vertex) {
      std::string t, name;
      ss >> t >> name;
      if (t == "list") throw std::runtime_error(path + ": list property in vertex");
      props.push_back({name, type_size(t), t});
    } else if (w == "end_header") {
      break;
    }
  }
  int ix = -1, iy = -1, iz = -1, stride = 0;
  std::vector<int> offset;
  for (size_t k = 0; k < props.size(); ++k) {
    offset.push_back(stride);
    stride += props[k].size;
    if (props[k].name == "x") ix = static_cast<int>(k);
    if (props[k].name == "y") iy = static_cast<int>(k);
    if (props[k].name == "z") iz = static_cast<int>(k);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw std::runtime_error(path + ": vertex has no x, y, z");
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(count);
  auto get = [&](const char* rec, int k) -> float {
    if (props[k].type == "double" || props[k].type == "float64") {
      double v;
      std::memcpy(&v, rec + offset[k], 8);
      return static_cast<float>(v);
    }
    if (props[k].size != 4) throw std::runtime_error(path + ": x/y/z must be float or double");
    float v;
    std::memcpy(&v, rec + offset[k], 4);
    return v;
  };
  if (binary) {
    std::vector<char> rec(stride);
    for (size_t i = 0; i < count; ++i) {
      if (!in.read(rec.data(), stride)) throw std::runtime_error(path + ": truncated vertex data");
      pts.emplace_back(get(rec.data(), ix), get(rec.data(), iy), get(rec.data(), iz));
    }
  } else {
    for (size_t i = 0; i < count; ++i) {
      if (!std::getline(in, line)) throw std::runtime_error(path + ": truncated vertex data");
      std::istringstream ss(line);
      std::vector<double> v(props.size());
      for (auto& x : v) ss >> x;
      pts.emplace_back(v[ix], v[iy], v[iz]);
    }
  }
  return pts;
}

}  // namespace tofslam::bench
