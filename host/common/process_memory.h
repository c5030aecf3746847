// What this process holds: its resident memory now and at its peak, and the machine's memory.
// The memory plan (solve/memory_plan.h) measures what is already resident instead of guessing it.
#pragma once
#include <cstdint>

namespace tpde {

// Now (/proc/self/statm); 0 where it cannot be read. Heap memory already freed is first handed
// back to the system (glibc's malloc_trim), so that what a plan compares with its budget is what
// the run holds: a finished stage's freed arrays (the pilot's estimates) otherwise stayed
// resident by a few MB that varied from run to run.
uint64_t resident_bytes();
uint64_t peak_resident_bytes();    // the peak so far (getrusage's ru_maxrss)
uint64_t physical_memory_bytes();  // the machine's memory (sysconf)

}  // namespace tpde
