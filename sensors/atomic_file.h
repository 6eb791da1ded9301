// Outputs are written to a temporary name in the same folder, then renamed, so an interrupted
// program never leaves a half-written file behind.
#pragma once

#include <functional>
#include <string>

namespace tofslam {

// Temporary sibling of `path` that keeps its extension (so libraries that pick the format from
// the extension, like cv::imwrite, still work): "dir/.name.tmp-PID.ext".
std::string TemporarySibling(const std::string& path);

// Writes `content` to `path` atomically. Throws std::runtime_error naming the path on failure.
void WriteFileAtomic(const std::string& path, const std::string& content);

// Calls write(tmp_path) and renames tmp_path to path when it returns true; removes the temporary
// otherwise (and on exceptions). Throws std::runtime_error when the write or rename fails.
void WriteAtomicWith(const std::string& path, const std::function<bool(const std::string&)>& write);

// The whole content of a file; empty when it cannot be read.
std::string ReadFileText(const std::string& path);

// Creates a directory (and parents); throws std::runtime_error with the path when it cannot.
void EnsureDirectory(const std::string& dir);

}  // namespace tofslam
