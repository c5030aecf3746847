// isa::dispatch: a hot host loop compiled twice, for the baseline x86-64 and for AVX2, the build
// the CPU runs chosen at each call (on x86-64 with GCC or clang; elsewhere the baseline alone).
// Either build does the same float operations in the same order: the build contracts none
// (-ffp-contract=off) and the AVX2 target adds no FMA, so the results are the same bytes; AVX2's
// gain is its rounding instructions (floor), three-operand forms and wider registers. The body is a
// lambda marked TPDE_ISA_BODY (always inlined), so it and what it inlines are compiled into both
// builds; tests/test_isa_clones.cpp runs both and compares their bytes (isa::test_hook_force).
#pragma once

namespace tpde::isa {

enum class Build { Cpu, Baseline, Avx2 };

// Whether this CPU (and its OS) run AVX2 code.
bool avx2_supported();
// Test hook: every dispatch runs `b` from now on (Build::Cpu: the CPU's choice again; Avx2 only
// where avx2_supported()). For tests that compare the builds; the product never calls it.
void test_hook_force(Build b);
// Whether dispatch runs the AVX2 build.
bool use_avx2();

#if defined(__x86_64__) && defined(__GNUC__)
#define TPDE_ISA_BODY __attribute__((always_inline))
template <class F>
__attribute__((target("avx2"))) void run_avx2(const F& body) {
  body();
}
template <class F>
void run_baseline(const F& body) {
  body();
}
template <class F>
void dispatch(const F& body) {
  if (use_avx2())
    run_avx2(body);
  else
    run_baseline(body);
}
#else
#define TPDE_ISA_BODY
template <class F>
void dispatch(const F& body) {
  body();
}
#endif

}  // namespace tpde::isa
