#pragma once
// Subnormal numbers (magnitudes below 2.2e-308) cost some hundred cycles per operation on x86: a model
// state that decays exponentially toward zero (a car left on fail-safe inputs coasting straight,
// its lateral states and carcass deflections shrinking) made a session tick 17 times slower
// (measured: 12.9 us instead of 0.7 us, tests/bench/session_bench BM_SessionTickFaultCost). The
// model therefore computes with subnormals flushed to zero (FTZ, and DAZ on x86), set for the span of
// each call into it and restored after, so the results are the same bits whichever thread steps it
// and whatever mode that thread is in. No physical quantity of the model is anywhere near 1e-308.

#if defined(__SSE2__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace hilemu::emulator {

class FlushSubnormals {
 public:
#if defined(__SSE2__) || defined(__x86_64__)
  FlushSubnormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | flush_to_zero | denormals_are_zero); }
  ~FlushSubnormals() { _mm_setcsr(saved_); }

 private:
  static constexpr unsigned flush_to_zero = 0x8000;       // MXCSR bit 15
  static constexpr unsigned denormals_are_zero = 0x0040;  // MXCSR bit 6
  unsigned saved_;
#elif defined(__aarch64__)
  FlushSubnormals() : saved_(__builtin_aarch64_get_fpcr64()) { __builtin_aarch64_set_fpcr64(saved_ | flush_to_zero); }
  ~FlushSubnormals() { __builtin_aarch64_set_fpcr64(saved_); }

 private:
  static constexpr unsigned long long flush_to_zero = 1ULL << 24;  // FPCR.FZ
  unsigned long long saved_;
#else
#error "hilemu's model needs a way to flush subnormals on this architecture (emulator/flush_subnormals.hpp)"
#endif

 public:
  FlushSubnormals(const FlushSubnormals&) = delete;
  FlushSubnormals& operator=(const FlushSubnormals&) = delete;
};

}  // namespace hilemu::emulator
