#pragma once
// Two wheels of an axle at a time: per-wheel code of the two-track model's RK stage written on pairs,
// so that one arithmetic operation covers both wheels (the stage's time follows its floating-point
// operations rather than its instruction count, docs/model.md section 12). A GCC/Clang vector
// extension: element-wise IEEE operations, so each lane gets exactly the bits of the scalar code, on
// SSE2, NEON or a target without either (no reduction, no reordering, no dependence on the machine).

#include <cstddef>

#include "emulator/wheel.hpp"

namespace hilemu::emulator::wheel_pair {

using Pair = double __attribute__((vector_size(16)));
using Mask = long long __attribute__((vector_size(16)));

// Wheels `first` and `first + 1` (front_left or rear_left) of a per-wheel array.
inline Pair pair_of(const PerWheel<double>& values, std::size_t first) {
  return Pair{values[first], values[first + 1]};
}
inline void store(Pair value, PerWheel<double>& values, std::size_t first) {
  values[first] = value[0];
  values[first + 1] = value[1];
}
inline Pair broadcast(double value) { return Pair{value, value}; }
inline Pair absolute(Pair v) { return reinterpret_cast<Pair>(reinterpret_cast<Mask>(v) & 0x7fffffffffffffffLL); }
inline Pair maximum(Pair a, Pair b) { return a < b ? b : a; }  // std::max(a, b) per element
inline Pair minimum(Pair a, Pair b) { return b < a ? b : a; }  // std::min(a, b) per element

}  // namespace hilemu::emulator::wheel_pair
