// Included by exactly one file of a test executable that initializes OpenNI2: the OpenNI2 drivers
// (loaded with dlopen, never unloaded, see sensors/live/openni2_source.cc) leak a few hundred bytes
// at initialization. These are not ours; LeakSanitizer reads this list at exit. Harmless without
// sanitizers.
#pragma once

extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOpenNI2.so\n"
         "leak:libPS1080.so\n"
         "leak:libPSLink.so\n"
         "leak:libOniFile.so\n"
         "leak:libDummyDevice.so\n";
}
