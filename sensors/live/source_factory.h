// Opens a Source from a command-line spec (slam_live --source SPEC):
//
//   replay:RUN                 a run directory, paced by options.rate (1 = sensor time, <= 0 = max)
//   udp:PORT | udp:HOST:PORT   wheel encoders, line protocol over UDP, bound to HOST (default all)
//   serial:PATH[@BAUD]         wheel encoders, line protocol over a serial port (default 115200)
//   openni2 | openni2:URI      OpenNI2 depth (+ colour) camera; URI: device URI or .oni file
//   v4l2:/dev/videoN | v4l2:N  colour camera through OpenCV's V4L2 capture
//   sim:SCENARIO               the simulator: not opened here (OpenSource returns nullptr)
#pragma once

#include <memory>
#include <string>

#include "sensors/io/run_reader.h"
#include "sensors/live/encoder_line_protocol.h"
#include "sensors/live/openni2_source.h"
#include "sensors/live/source.h"
#include "sensors/live/v4l2_color_source.h"

namespace tofslam {

struct SourceOptions {
  double rate = 1.0;               // replay pacing (1 = sensor time, <= 0 = as fast as possible)
  RunOpenOptions run;              // how replay:RUN is opened
  EncoderProtocolOptions encoder;  // udp: and serial:
  int default_baud = 115200;       // serial: without @BAUD
  OpenNI2Options openni2;          // openni2: (the URI comes from the spec)
  V4l2ColorOptions v4l2;           // v4l2:
  std::string Validate() const;
};

// Throws std::invalid_argument for a malformed or unknown spec (listing the accepted forms),
// InputError for an invalid run, std::runtime_error when a device cannot be opened. Returns
// nullptr for "sim:..." so that the caller can build the simulator source itself.
std::unique_ptr<Source> OpenSource(const std::string& spec, const SourceOptions& options = {});

// The accepted forms, one per line (for --help and error messages).
std::string SourceSpecHelp();

}  // namespace tofslam
