// libjpeg's error handling for the decoder and the encoder: errors arrive through a callback that
// must not return, so it keeps the message and jumps back to the caller's setjmp.
#pragma once

#include <csetjmp>
#include <cstddef>
#include <cstdio>

// jpeglib.h needs size_t and FILE declared before it (the block above).
#include <jpeglib.h>

namespace tofslam::jpeg {

struct ErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {0};
};

[[noreturn]] inline void OnError(j_common_ptr info) {
  auto* err = reinterpret_cast<ErrorManager*>(info->err);
  err->pub.format_message(info, err->message);
  std::longjmp(err->jump, 1);
}

}  // namespace tofslam::jpeg
