#pragma once
// Counts heap allocations made by the current thread while an AllocationCounter is alive (the test
// binary replaces the global operator new for this).

#include <cstddef>

namespace hilemu::can_io::testing {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  std::size_t allocations() const;
};

}  // namespace hilemu::can_io::testing
