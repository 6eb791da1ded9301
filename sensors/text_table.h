// Line-oriented text files ("stamp value value ..." with '#' comments), as in TUM RGB-D.
// Every parse error names the file and the line.
#pragma once

#include <string>
#include <vector>

namespace tofslam {

struct TextRow {
  int line = 0;                     // 1-based line number in the file
  std::vector<std::string> fields;  // whitespace-separated fields
};

// Reads all non-comment, non-empty lines. Throws InputError when the file cannot be opened.
std::vector<TextRow> ReadTextTable(const std::string& path);

// Parses a finite double; throws InputError(file, line, "field NAME: 'x' is not a number").
double ParseDouble(const std::string& file, int line, const std::string& field_name,
                   const std::string& text);
long long ParseInt(const std::string& file, int line, const std::string& field_name,
                   const std::string& text);
// The same without throwing (streams that count bad lines): false with the message in `error`.
bool TryParseDouble(const std::string& text, const std::string& field_name, double* v,
                    std::string* error);
bool TryParseInt(const std::string& text, const std::string& field_name, long long* v,
                 std::string* error);

// Checks that row has between min and max fields.
void RequireFieldCount(const std::string& file, const TextRow& row, size_t min, size_t max,
                       const std::string& layout);

// Formats a double with 9 significant digits (%.9g) / fixed stamps (%.6f).
std::string FormatDouble(double v);
std::string FormatStamp(double stamp);

}  // namespace tofslam
