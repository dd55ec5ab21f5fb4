#pragma once
// A counting global allocation hook for tests: every operator new and malloc in the process
// goes through these counters while counting is on.
#include <cstddef>

namespace pa10::test {
/// False in AddressSanitizer / ThreadSanitizer builds, where the hook cannot replace the
/// allocator: the counters then stay 0 and tests must not read them as a result.
bool counting_supported();
void start_counting();
/// Stops counting and returns the number of allocations since start_counting().
std::size_t stop_counting();
/// The same, counting only the allocations of the calling thread (other threads may allocate).
void start_counting_this_thread();
std::size_t stop_counting_this_thread();
}  // namespace pa10::test
