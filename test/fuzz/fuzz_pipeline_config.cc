// The pipeline's --config YAML (LoadPipelineConfig): valid configs validate, others are InputError.
#include "apps/pipeline/pipeline_config.h"
#include "sensors/input_error.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = tofslam::fuzz::WriteInput("config.yaml", data, size);
  try {
    tofslam::pipeline::PipelineConfig c;
    tofslam::pipeline::LoadPipelineConfig(path, &c);
    if (!c.Validate().empty())
      tofslam::fuzz::Finding("accepted an invalid config: " + c.Validate());
  } catch (const tofslam::InputError&) {
  }
  return 0;
}
