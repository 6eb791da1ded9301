// run.yaml (LoadRunConfig): every input is either a valid RunConfig or an InputError.
#include "sensors/input_error.h"
#include "sensors/io/run_config_io.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = tofslam::fuzz::WriteInput("run.yaml", data, size);
  try {
    const tofslam::RunConfig c = tofslam::LoadRunConfig(path);
    if (!c.Validate().empty())
      tofslam::fuzz::Finding("accepted an invalid config: " + c.Validate());
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
