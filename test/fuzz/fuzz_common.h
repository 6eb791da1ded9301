// Shared helpers of the libFuzzer targets (one per reader, scripts/fuzz.sh). Readers take paths,
// so each input is written to a file in a private temporary folder first. A reader may reject an
// input only with InputError ("file:line: what"); any other exception, a crash, a sanitizer
// report or a hang is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

namespace tofslam::fuzz {

// A folder of its own for this process (removed at exit; the string is never destroyed, so the
// exit handler can still use it after static destruction). In /dev/shm when there is one: on
// ext4, rewriting a file with O_TRUNC flushes it to disk at close, which cost a third of the time.
inline const std::string& ScratchDir() {
  static const std::string* dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    auto* templ = new std::string((base / "tofslam-fuzz-XXXXXX").string());
    if (::mkdtemp(templ->data()) == nullptr) std::abort();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(), ec);
    });
    return templ;
  }();
  return *dir;
}

inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// names[i] with contents[i], in dir.
inline void WriteFiles(const std::string& dir, const char* const* names,
                       const char* const* contents, size_t n) {
  for (size_t i = 0; i < n; ++i) WriteText(dir + "/" + names[i], contents[i]);
}

// The input as one file of an otherwise valid folder, for one reader call: the valid content is
// put back afterwards however the reader ends (rewriting the whole folder per input took most of
// the time).
class FuzzedFile {
 public:
  FuzzedFile(std::string path, const char* valid, const uint8_t* data, size_t size)
      : path_(std::move(path)), valid_(valid) {
    WriteText(path_, std::string(reinterpret_cast<const char*>(data), size));
  }
  ~FuzzedFile() { WriteText(path_, valid_); }
  FuzzedFile(const FuzzedFile&) = delete;
  FuzzedFile& operator=(const FuzzedFile&) = delete;

 private:
  std::string path_;
  const char* valid_;
};

// A finding that is not a crash: print it and abort so libFuzzer keeps the input.
[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::abort();
}

}  // namespace tofslam::fuzz
