#pragma once
// Counts the process's heap allocations (alloc_counter.cpp interposes the C allocator, which
// operator new, Eigen and MuJoCo all end in), for tests and benchmarks that prove a code path
// allocates nothing. Usage: AllocationScope scope; run(); EXPECT_EQ(scope.count(), 0);

#include <cstddef>

namespace armrehab::testing {

long allocation_count();

class AllocationScope {
 public:
  AllocationScope() : start_(allocation_count()) {}
  long count() const { return allocation_count() - start_; }

 private:
  long start_;
};

}  // namespace armrehab::testing
