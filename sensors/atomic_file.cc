#include "sensors/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "sensors/interrupt_cleanup.h"

namespace tofslam {

namespace fs = std::filesystem;

std::string TemporarySibling(const std::string& path) {
  const fs::path p(path);
  const std::string tmp_name =
      "." + p.stem().string() + ".tmp-" + std::to_string(::getpid()) + p.extension().string();
  return (p.parent_path() / tmp_name).string();
}

void WriteAtomicWith(const std::string& path,
                     const std::function<bool(const std::string&)>& write) {
  const std::string tmp = TemporarySibling(path);
  struct Registration {  // removed by the interrupt handler until renamed or removed here
    int slot;
    ~Registration() { UnregisterTemporary(slot); }
  } registration{RegisterTemporary(tmp)};
  bool ok = false;
  try {
    ok = write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write file");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = fs::is_directory(path) ? "it is a directory" : ec.message();
    fs::remove(tmp, ec);  // (overwrites ec: the message is taken first)
    throw std::runtime_error(path + ": cannot rename temporary file into place: " + why);
  }
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  WriteAtomicWith(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    return static_cast<bool>(out);
  });
}

std::string ReadFileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void EnsureDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw std::runtime_error(dir + ": cannot create output directory" +
                             (ec ? ": " + ec.message() : std::string()));
  }
  // Check that we can actually write there (permissions, read-only mounts).
  const std::string probe =
      (fs::path(dir) / (".write-probe-" + std::to_string(::getpid()))).string();
  std::ofstream out(probe);
  if (!out) throw std::runtime_error(dir + ": output directory is not writable");
  out.close();
  fs::remove(probe, ec);
}

}  // namespace tofslam
