// A counting replacement of the global allocation functions (operator new/delete and malloc &
// co.), for the tests that prove a hot path never touches the heap. Replacements must be defined
// once per program: include this header in exactly one source file of a test binary.
//
// Under AddressSanitizer the sanitizer owns the allocator (memory it hands out must go back to
// it), so nothing is replaced there: its allocation hook counts every malloc and operator new.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define MBGEN_COUNTING_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MBGEN_COUNTING_UNDER_ASAN 1
#endif
#endif

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

#if defined(MBGEN_COUNTING_UNDER_ASAN)
#include <sanitizer/allocator_interface.h>
#endif

namespace mbgen::testing::allocation_counter {
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};

inline void note_allocation() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
}
}  // namespace mbgen::testing::allocation_counter

using mbgen::testing::allocation_counter::note_allocation;

#if defined(MBGEN_COUNTING_UNDER_ASAN)
namespace mbgen::testing::allocation_counter {
inline void on_sanitizer_malloc(const volatile void*, std::size_t) { note_allocation(); }
inline void on_sanitizer_free(const volatile void*) {}
inline const int hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(on_sanitizer_malloc, on_sanitizer_free);
}  // namespace mbgen::testing::allocation_counter
#else
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void __libc_free(void*);

extern "C" void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) {
  note_allocation();
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) {
  note_allocation();
  return __libc_realloc(pointer, size);
}
extern "C" void free(void* pointer) { __libc_free(pointer); }

void* operator new(std::size_t size) {
  note_allocation();
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  note_allocation();
  void* p = nullptr;
  if (posix_memalign(&p, std::max<std::size_t>(static_cast<std::size_t>(align), sizeof(void*)),
                     size == 0 ? 1 : size) != 0)
    throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
// The nothrow forms too: std::stable_sort's temporary buffer comes from them.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  note_allocation();
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif  // MBGEN_COUNTING_UNDER_ASAN

namespace mbgen::testing {

// Counts the heap allocations made while `body` runs.
template <typename Body>
long allocations_during(Body&& body) {
  using namespace allocation_counter;
  allocations = 0;
  counting = true;
  body();
  counting = false;
  return allocations.load();
}

}  // namespace mbgen::testing
