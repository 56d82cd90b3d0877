// A counting global allocator for the tests that prove the hot paths do not touch the heap
// (README, "How it works"): linked into the binaries that need it (geo_alloc_tests,
// geo_conformance_tests), never into geo_tests, because the replacement is program-wide.
//
// Two entry points are counted: every form of operator new, and the C allocator. Eigen's
// dynamic matrices allocate through std::malloc, not operator new, so counting only operator
// new would miss them; malloc, calloc, realloc and the aligned forms are therefore interposed
// too (glibc exports its own implementations as __libc_*, to which allocation_counter.cc
// forwards). The replacements count only while a Counting scope is open; each binary that links
// them keeps a positive control showing that both routes are seen.
#pragma once

namespace geo::tests {

namespace allocation_counter_detail {
// Out of line (allocation_counter.cc) on purpose: GCC treats malloc as a builtin that touches no
// other memory, so it may move the loads and stores of a counter that it can see across a
// malloc call. Opaque calls cannot be moved across it, so they bracket what is counted.
/// Resets the count and starts counting.
void start();
/// Stops counting; returns the allocations since start().
long stop();
}  // namespace allocation_counter_detail

/// Counts the heap allocations made while it is alive (not reentrant). Keep gtest assertions
/// outside the scope: their messages allocate.
class Counting {
 public:
  Counting() { allocation_counter_detail::start(); }
  ~Counting() { allocation_counter_detail::stop(); }
  Counting(const Counting&) = delete;
  Counting& operator=(const Counting&) = delete;
  long stop() { return allocation_counter_detail::stop(); }
};

}  // namespace geo::tests
