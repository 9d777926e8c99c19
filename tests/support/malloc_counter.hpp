#pragma once
// Counts calls to malloc, calloc, realloc and the aligned allocators in the
// test binary that links malloc_counter.cpp. operator new (see
// allocation_counter.hpp) is not enough where Eigen is involved: Eigen
// allocates its Dynamic matrices with std::malloc.

namespace binlight::testing {

long malloc_calls();

}  // namespace binlight::testing
