#include "sensors/interrupt_cleanup.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace tofslam {
namespace {

// A fixed table the handler can read without locks or allocation (async-signal-safe: atomics
// and unlink only). A slot is kFree, kFilling (path being copied: skipped) or kArmed.
constexpr int kSlots = 64;
constexpr size_t kPathBytes = 4096;
enum SlotState : int { kFree = 0, kFilling = 1, kArmed = 2 };
std::atomic<int> g_state[kSlots];
char g_path[kSlots][kPathBytes];
std::atomic<int> g_child{0};

void OnInterrupt(int sig) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_state[i].load() == kArmed) ::unlink(g_path[i]);
  }
  if (const int child = g_child.load(); child > 0) ::kill(child, sig);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void InstallInterruptCleanup() {
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int RegisterTemporary(const std::string& path) {
  if (path.size() >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_state[i].compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(g_path[i], path.c_str(), path.size() + 1);
    g_state[i].store(kArmed);
    return i;
  }
  return -1;
}

void UnregisterTemporary(int slot) {
  if (slot >= 0 && slot < kSlots) g_state[slot].store(kFree);
}

void SetChildToSignal(int pid) { g_child.store(pid); }

}  // namespace tofslam
