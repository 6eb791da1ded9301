// SIGINT / SIGTERM in a tool without a stop flag of its own: the temporary files being written
// (sensors/atomic_file.h) are removed and a running child gets the signal too, then the process
// dies of the signal as before, so an interrupted tool leaves neither a half file nor an orphan
// ".name.tmp-PID" file.
#pragma once

#include <string>

namespace tofslam {

// Installs the SIGINT / SIGTERM handler (call once, first thing in main).
void InstallInterruptCleanup();

// A temporary file that the handler removes while registered; WriteAtomicWith registers its
// temporary for the duration of the write. Returns a slot for UnregisterTemporary (-1 when all
// slots are taken: that file is then not cleaned up, nothing else changes).
int RegisterTemporary(const std::string& path);
void UnregisterTemporary(int slot);

// A child process (slam_benchmark's cells) that the handler passes the signal on to, so that it
// stops and cleans up too instead of running on as an orphan; 0: none.
void SetChildToSignal(int pid);

}  // namespace tofslam
