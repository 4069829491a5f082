#pragma once
// Counts heap allocations made through operator new, for tests that prove a code path allocates
// nothing. Usage: AllocationScope scope; run(); EXPECT_EQ(scope.count(), 0);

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
