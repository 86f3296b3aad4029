#pragma once
// Per-wheel values. Every per-wheel array in the model is indexed front_left, front_right, rear_left,
// rear_right, so that CSV columns, CAN mappings and the equations all agree on one order.

#include <array>
#include <cstddef>
#include <string_view>

namespace hilemu::emulator {

template <typename T>
using PerWheel = std::array<T, 4>;

namespace wheel {
inline constexpr std::size_t front_left = 0;
inline constexpr std::size_t front_right = 1;
inline constexpr std::size_t rear_left = 2;
inline constexpr std::size_t rear_right = 3;
inline constexpr std::size_t count = 4;

inline constexpr std::array<std::string_view, count> names{"front_left", "front_right", "rear_left", "rear_right"};

constexpr bool is_front(std::size_t index) { return index < 2; }
constexpr bool is_left(std::size_t index) { return index % 2 == 0; }
}  // namespace wheel

enum class Axle { front, rear };

constexpr Axle axle_of(std::size_t wheel_index) { return wheel::is_front(wheel_index) ? Axle::front : Axle::rear; }

}  // namespace hilemu::emulator
