#pragma once
// Counts heap allocations made through the global operator new in a test binary that links
// imacatch_alloc_counter. Used to prove that real-time ticks allocate nothing.
#include <cstddef>

namespace imacatch::test {

// Number of calls to any global operator new (all overloads) since the program started.
std::size_t allocation_count() noexcept;

// Counts allocations between construction and count().
class AllocationScope {
public:
  AllocationScope() noexcept : start_(allocation_count()) {}
  std::size_t count() const noexcept { return allocation_count() - start_; }

private:
  std::size_t start_;
};

}  // namespace imacatch::test
