// Replaces glibc's allocation entry points with counting versions that hand
// on to glibc's own (__libc_malloc and friends, exported for exactly this).
// Not under AddressSanitizer, whose allocator they would bypass.

#include "malloc_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)

long binlight::testing::malloc_calls() {
    return 0;
}

bool binlight::testing::malloc_counting() {
    return false;
}

#else

extern "C" {
void* __libc_malloc(std::size_t size);
void __libc_free(void* p);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
std::atomic<long> g_calls{0};

void count() {
    g_calls.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {

void* malloc(std::size_t size) noexcept {
    count();
    return __libc_malloc(size);
}

void free(void* p) noexcept {
    __libc_free(p);
}

void* calloc(std::size_t n, std::size_t size) noexcept {
    count();
    return __libc_calloc(n, size);
}

void* realloc(void* p, std::size_t size) noexcept {
    count();
    return __libc_realloc(p, size);
}

void* memalign(std::size_t alignment, std::size_t size) noexcept {
    count();
    return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
    count();
    return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
    count();
    void* p = __libc_memalign(alignment, size);
    if (p == nullptr) {
        return ENOMEM;
    }
    *out = p;
    return 0;
}

}  // extern "C"

long binlight::testing::malloc_calls() {
    return g_calls.load(std::memory_order_relaxed);
}

bool binlight::testing::malloc_counting() {
    return true;
}

#endif
