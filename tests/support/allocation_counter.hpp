#pragma once
// Counts the heap allocations (global operator new) made by the current thread while an
// AllocationCounter is alive: the tests' proof that per-frame, per-step and per-tick paths never
// touch the heap. Linking hilemu_test_support replaces the global operator new and delete of the
// test binary (plain malloc/free underneath, so sanitizers still see every allocation).

#include <cstddef>

namespace hilemu::test_support {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  // Allocations by this thread since construction.
  std::size_t allocations() const;
  // Bytes requested by them, in all and by the largest one (a bound on what a reader holds at once).
  std::size_t bytes() const;
  std::size_t largest_allocation() const;
};

}  // namespace hilemu::test_support
