// pthread_setname_np, and setpriority on the calling thread's id (Linux applies PRIO_PROCESS to
// one thread).
#include "apps/pipeline/thread_priority.h"

#include <pthread.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>

namespace tofslam::pipeline {

void ConfigureHelperThread(const std::string& name) {
  (void)pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
  const id_t tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, tid);
  if (current == -1 && errno != 0) return;
  (void)setpriority(PRIO_PROCESS, tid, current + kHelperNice);
}

}  // namespace tofslam::pipeline
