// Counts global operator new to prove that a model step (and reading its outputs) allocates nothing:
// a HIL loop at 1 kHz must not touch the heap.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cmath>
#include <new>
#include <vector>

#include "tests/emulator/test_support.hpp"

namespace {
std::atomic<long> allocations{0};
}

__attribute__((noinline)) void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc{};
}
// noinline: GCC 12 otherwise sees free() on memory from new at inlined call sites and warns
// (-Wmismatched-new-delete); the pair malloc/free is exactly what these replacements do.
__attribute__((noinline)) void operator delete(void* memory) noexcept { std::free(memory); }
__attribute__((noinline)) void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }

namespace hilemu::emulator {
namespace {

TEST(Allocation, ModelStepsAndOutputsNeverAllocate) {
  for (const char* name : testing::all_presets) {
    for (ModelKind kind : {ModelKind::two_track, ModelKind::bicycle}) {
      const VehicleParameters parameters = testing::preset(name);
      Vehicle vehicle{parameters, 0.001, kind};
      vehicle.reset(10.0);
      VehicleInputs inputs;
      double sink = 0.0;
      const long before = allocations.load();
      for (int i = 0; i < 5000; ++i) {
        inputs.accelerator_pedal = i < 2500 ? 0.5 : 0.0;
        inputs.master_cylinder_pressure = i < 2500 ? 0.0 : 30e5;
        inputs.steering_wheel_angle = std::sin(i * 0.002);
        inputs.steering_mode = i % 1000 < 500 ? SteeringInputMode::wheel_angle : SteeringInputMode::driver_torque;
        inputs.esc.active = i % 700 < 100;
        vehicle.step(inputs);
        sink += vehicle.outputs().yaw_rate;
      }
      EXPECT_EQ(allocations.load() - before, 0) << name;
      EXPECT_TRUE(std::isfinite(sink));
    }
  }
}

TEST(Allocation, CounterSeesAllocations) {
  const long before = allocations.load();
  std::vector<int> values(16, 3);
  EXPECT_EQ(allocations.load() - before, 1) << "the counting operator new is in effect";
  EXPECT_EQ(values[15], 3);
}

}  // namespace
}  // namespace hilemu::emulator
