#pragma once
// Counts heap allocations (global operator new) made by this thread while a counter is alive, to
// prove that the per-frame paths allocate nothing. allocation_counter.cpp replaces operator new.

#include <cstddef>

namespace hilemu::dbc::test {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  std::size_t count() const;
};

}  // namespace hilemu::dbc::test
