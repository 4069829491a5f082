#pragma once
// Counts the process's heap allocations, so that `armrehab bench rt` can confirm that the ticks
// it times allocate nothing. alloc_probe.cpp interposes the C allocator (glibc), which operator
// new, Eigen and MuJoCo all end in; the same approach as tests/support/alloc_counter.cpp.

namespace armrehab::app {

// malloc, calloc, realloc, memalign, aligned_alloc and posix_memalign calls since start-up.
long allocation_count();

}  // namespace armrehab::app
