#pragma once
// Counts calls to malloc, calloc, realloc and the aligned allocators in the
// test binary that links malloc_counter.cpp. operator new (see
// allocation_counter.hpp) is not enough where Eigen is involved: Eigen
// allocates its Dynamic matrices with std::malloc.

namespace binlight::testing {

long malloc_calls();
// False where the counting versions are not installed: AddressSanitizer
// brings its own allocator, which must not be handed on to glibc's.
// malloc_calls() is then always 0.
bool malloc_counting();

}  // namespace binlight::testing
