// What this process holds: its resident memory now and at its peak, and the machine's memory.
// The memory plan (solve/memory_plan.h) measures what is already resident instead of guessing it.
#pragma once
#include <cstdint>

namespace tpde {

uint64_t resident_bytes();         // now (/proc/self/statm); 0 where it cannot be read
uint64_t peak_resident_bytes();    // the peak so far (getrusage's ru_maxrss)
uint64_t physical_memory_bytes();  // the machine's memory (sysconf)

}  // namespace tpde
