// A run directory's index files (RunReader::Open): the first byte picks which file the rest of
// the input becomes (odometry.txt, depth.txt, amplitude.txt, rgb.txt, groundtruth.txt,
// landmarks.yaml); run.yaml and the other files are small and valid.
#include <filesystem>

#include "sensors/input_error.h"
#include "sensors/io/run_reader.h"
#include "test/fuzz/fuzz_common.h"

namespace {

const char* kRunYaml = R"(name: fuzz
tof:
  intrinsics: {width_px: 8, height_px: 6, fx_px: 10, fy_px: 10, cx_px: 3.5, cy_px: 2.5}
rgb:
  intrinsics: {width_px: 8, height_px: 6, fx_px: 10, fy_px: 10, cx_px: 3.5, cy_px: 2.5}
wheels: {counter_bits: 16}
)";
const char* kFiles[] = {"odometry.txt", "depth.txt",       "amplitude.txt",
                        "rgb.txt",      "groundtruth.txt", "landmarks.yaml"};
const char* kValid[] = {"0.0 0 0\n0.1 10 10\n",
                        "0.0 depth/0.png\n0.1 depth/1.png\n",
                        "0.0 a/0.png\n0.1 a/1.png\n",
                        "0.05 rgb/0.png\n",
                        "0.0 0 0 0 0 0 0 1\n0.1 0.1 0 0 0 0 0 1\n",
                        "family: tag36h11\ntags: []\n"};

// The valid run, written once.
const std::string& RunDir() {
  static const std::string dir = [] {
    const std::string d = tofslam::fuzz::ScratchDir() + "/run";
    std::filesystem::create_directories(d);
    tofslam::fuzz::WriteText(d + "/run.yaml", kRunYaml);
    tofslam::fuzz::WriteFiles(d, kFiles, kValid, 6);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string& dir = RunDir();
  const size_t pick = data[0] % 6;
  const tofslam::fuzz::FuzzedFile input(dir + "/" + kFiles[pick], kValid[pick], data + 1, size - 1);
  try {
    tofslam::RunOpenOptions o;
    o.check_images_exist = false;
    const tofslam::RunReader run = tofslam::RunReader::Open(dir, o);
    for (size_t i = 1; i < run.encoders().size(); ++i) {
      if (!(run.encoders()[i].stamp > run.encoders()[i - 1].stamp)) {
        tofslam::fuzz::Finding("encoder stamps not increasing");
      }
    }
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
