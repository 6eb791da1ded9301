#include "sensors/text_table.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sensors/input_error.h"

namespace tofslam {

std::vector<TextRow> ReadTextTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::vector<TextRow> rows;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const size_t first = text.find_first_not_of(" \t");
    if (first == std::string::npos || text[first] == '#') continue;
    TextRow row;
    row.line = line;
    std::istringstream ss(text);
    std::string f;
    while (ss >> f) row.fields.push_back(f);
    rows.push_back(std::move(row));
  }
  if (in.bad()) throw InputError(path, line, "read error");
  return rows;
}

bool TryParseDouble(const std::string& text, const std::string& field_name, double* v,
                    std::string* error) {
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE) {
    *error = "field " + field_name + ": '" + text + "' is not a number";
    return false;
  }
  if (!std::isfinite(*v)) {
    *error = "field " + field_name + ": '" + text + "' is not finite";
    return false;
  }
  return true;
}

bool TryParseInt(const std::string& text, const std::string& field_name, long long* v,
                 std::string* error) {
  errno = 0;
  char* end = nullptr;
  *v = std::strtoll(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE) {
    *error = "field " + field_name + ": '" + text + "' is not an integer";
    return false;
  }
  return true;
}

double ParseDouble(const std::string& file, int line, const std::string& field_name,
                   const std::string& text) {
  double v = 0.0;
  std::string error;
  if (!TryParseDouble(text, field_name, &v, &error)) throw InputError(file, line, error);
  return v;
}

long long ParseInt(const std::string& file, int line, const std::string& field_name,
                   const std::string& text) {
  long long v = 0;
  std::string error;
  if (!TryParseInt(text, field_name, &v, &error)) throw InputError(file, line, error);
  return v;
}

void RequireFieldCount(const std::string& file, const TextRow& row, size_t min, size_t max,
                       const std::string& layout) {
  if (row.fields.size() < min || row.fields.size() > max) {
    throw InputError(
        file, row.line,
        "expected '" + layout + "' but found " + std::to_string(row.fields.size()) + " fields");
  }
}

std::string FormatDouble(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string FormatStamp(double stamp) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", stamp);
  return buf;
}

}  // namespace tofslam
