// Which build isa::dispatch runs: the CPU's choice, read once, unless a test forces one.
#include "common/isa_clones.h"

#include <atomic>

namespace tpde::isa {
namespace {
std::atomic<Build> forced{Build::Cpu};
}  // namespace

bool avx2_supported() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
#else
  return false;
#endif
}

void test_hook_force(Build b) { forced.store(b, std::memory_order_relaxed); }

bool use_avx2() {
  switch (forced.load(std::memory_order_relaxed)) {
    case Build::Baseline:
      return false;
    case Build::Avx2:
      return avx2_supported();
    case Build::Cpu:
      break;
  }
  return avx2_supported();
}

}  // namespace tpde::isa
