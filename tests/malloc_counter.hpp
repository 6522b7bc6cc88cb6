#pragma once
// Counts heap allocations for tests that assert a hot loop does not
// allocate: interposes glibc's malloc for the whole test program (Eigen and
// operator new both end there; forwarding to __libc_malloc keeps free and
// realloc consistent). Include it in exactly one source file of a test
// executable. Under AddressSanitizer, which owns malloc, counting is off
// (LOOKAHEAD_COUNT_MALLOC is 0) and such checks must be skipped.

#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define LOOKAHEAD_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LOOKAHEAD_COUNT_MALLOC 0
#endif
#endif
#ifndef LOOKAHEAD_COUNT_MALLOC
#define LOOKAHEAD_COUNT_MALLOC 1
#endif

#if LOOKAHEAD_COUNT_MALLOC
namespace {
std::size_t g_mallocs = 0;
}
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  ++g_mallocs;
  return __libc_malloc(size);
}
#endif
