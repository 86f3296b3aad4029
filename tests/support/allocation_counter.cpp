#include "tests/support/allocation_counter.hpp"

#include <cstdlib>
#include <new>

namespace {

// Per thread: a test counts the thread it drives, not a helper thread (I/O, logging) beside it.
thread_local bool counting = false;
thread_local std::size_t counted = 0;
thread_local std::size_t counted_bytes = 0;
thread_local std::size_t largest = 0;

void* allocate(std::size_t size, std::size_t alignment = 0) noexcept {
  if (counting) {
    ++counted;
    counted_bytes += size;
    if (size > largest) largest = size;
  }
  if (size == 0) size = 1;
  if (alignment > alignof(std::max_align_t)) {
    return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
  }
  return std::malloc(size);
}

void* allocate_or_throw(std::size_t size, std::size_t alignment = 0) {
  if (void* memory = allocate(size, alignment)) return memory;
  throw std::bad_alloc();
}

}  // namespace

namespace hilemu::test_support {

AllocationCounter::AllocationCounter() {
  counted = 0;
  counted_bytes = 0;
  largest = 0;
  counting = true;
}

AllocationCounter::~AllocationCounter() { counting = false; }

std::size_t AllocationCounter::allocations() const { return counted; }
std::size_t AllocationCounter::bytes() const { return counted_bytes; }
std::size_t AllocationCounter::largest_allocation() const { return largest; }

}  // namespace hilemu::test_support

// noinline: GCC 12 otherwise sees free() on memory from new at inlined call sites and warns
// (-Wmismatched-new-delete); the pair malloc/free is exactly what these replacements do.
__attribute__((noinline)) void* operator new(std::size_t size) { return allocate_or_throw(size); }
__attribute__((noinline)) void* operator new[](std::size_t size) { return allocate_or_throw(size); }
__attribute__((noinline)) void* operator new(std::size_t size, std::align_val_t alignment) {
  return allocate_or_throw(size, static_cast<std::size_t>(alignment));
}
__attribute__((noinline)) void* operator new[](std::size_t size, std::align_val_t alignment) {
  return allocate_or_throw(size, static_cast<std::size_t>(alignment));
}
__attribute__((noinline)) void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return allocate(size);
}
__attribute__((noinline)) void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return allocate(size);
}
__attribute__((noinline)) void operator delete(void* memory) noexcept { std::free(memory); }
__attribute__((noinline)) void operator delete[](void* memory) noexcept { std::free(memory); }
__attribute__((noinline)) void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
__attribute__((noinline)) void operator delete[](void* memory, std::size_t) noexcept { std::free(memory); }
__attribute__((noinline)) void operator delete(void* memory, std::align_val_t) noexcept { std::free(memory); }
__attribute__((noinline)) void operator delete[](void* memory, std::align_val_t) noexcept { std::free(memory); }
__attribute__((noinline)) void operator delete(void* memory, std::size_t, std::align_val_t) noexcept {
  std::free(memory);
}
__attribute__((noinline)) void operator delete[](void* memory, std::size_t, std::align_val_t) noexcept {
  std::free(memory);
}
