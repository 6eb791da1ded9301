# One warnings policy for every tofslam target (STYLE.md habit 9).
function(tofslam_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wno-deprecated-declarations)
endfunction()
