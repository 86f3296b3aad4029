#pragma once
// The random numbers of the faults (noise, probabilistic drops): a pure function of the schedule's
// seed, the fault's number in the run and the tick, so that a replay draws exactly the same numbers
// whatever ran before. splitmix64 (Steele, Lea, Flood 2014) and our own uniform and Gaussian
// transforms: the std:: distributions give different numbers from one standard library to the next,
// and the log and cos are the model's own (emulator/portable_math.hpp), whatever the CPU's libm.

#include <cmath>
#include <cstdint>

#include "emulator/portable_math.hpp"

namespace hilemu::hil::faults {

constexpr std::uint64_t splitmix64(std::uint64_t value) noexcept {
  value += 0x9E3779B97F4A7C15ULL;
  value = (value ^ (value >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  value = (value ^ (value >> 27U)) * 0x94D049BB133111EBULL;
  return value ^ (value >> 31U);
}

// 64 random bits for (seed, fault, tick, draw).
constexpr std::uint64_t fault_random_bits(std::uint64_t seed, std::uint64_t fault, std::uint64_t tick,
                                          std::uint64_t draw = 0) noexcept {
  return splitmix64(splitmix64(splitmix64(splitmix64(seed) ^ fault) ^ tick) ^ draw);
}

// Uniform in [0, 1): the top 53 bits.
constexpr double unit_interval(std::uint64_t bits) noexcept { return static_cast<double>(bits >> 11U) * 0x1.0p-53; }

// A standard normal number (Box-Muller on two draws).
inline double standard_normal(std::uint64_t seed, std::uint64_t fault, std::uint64_t tick) noexcept {
  const double radius = 1.0 - unit_interval(fault_random_bits(seed, fault, tick, 0));  // (0, 1]
  const double angle = unit_interval(fault_random_bits(seed, fault, tick, 1));
  return std::sqrt(-2.0 * emulator::portable::log(radius)) * emulator::portable::cos(6.283185307179586 * angle);
}

}  // namespace hilemu::hil::faults
