# One warnings policy for every tofslam target (STYLE.md habit 9). Sanitizer builds at -O2 make
# GCC 12 report maybe-uninitialized false positives inside std::regex and Eigen, so that one
# warning is not an error there.
function(tofslam_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wno-deprecated-declarations)
  if(TOFSLAM_SANITIZE)
    target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized)
  endif()
endfunction()
