#include "alloc_hook.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_count{0};
__attribute__((tls_model("initial-exec"))) thread_local bool t_counting = false;
__attribute__((tls_model("initial-exec"))) thread_local std::size_t t_count = 0;
[[maybe_unused]] void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
  if (t_counting) ++t_count;
}
}  // namespace

// Under AddressSanitizer or ThreadSanitizer the sanitizer owns the allocator: replacing malloc
// or operator new breaks its runtime at start-up. There the hook replaces nothing and says so
// (counting_supported() is false); Eigen's EIGEN_RUNTIME_NO_MALLOC check still applies.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PA10_HOOK_MALLOC 0
#else
#define PA10_HOOK_MALLOC 1
// glibc's own allocator entry point, so that the hook needs no dlsym (which may allocate).
extern "C" void* __libc_malloc(std::size_t);
static void* real_malloc(std::size_t n) { return __libc_malloc(n); }
#endif

namespace pa10::test {
void start_counting() {
  g_count = 0;
  g_counting = true;
}
std::size_t stop_counting() {
  g_counting = false;
  return g_count.load();
}
void start_counting_this_thread() {
  t_count = 0;
  t_counting = true;
}
std::size_t stop_counting_this_thread() {
  t_counting = false;
  return t_count;
}
}  // namespace pa10::test

namespace pa10::test {
bool counting_supported() { return PA10_HOOK_MALLOC != 0; }
}  // namespace pa10::test

#if PA10_HOOK_MALLOC
// malloc itself (catches C allocations and Eigen's aligned_malloc, which calls malloc).
extern "C" void* malloc(std::size_t n) {
  note();
  return real_malloc(n);
}

void* operator new(std::size_t n) {
  note();
  if (void* p = real_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return real_malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return operator new(n, std::nothrow);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif  // PA10_HOOK_MALLOC
