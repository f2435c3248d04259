// Which sanitiser this translation unit is built with (GCC's __SANITIZE_*__ macros, clang's
// __has_feature), and the sanitisers' allocator statistics: under ASan or TSan malloc is the
// sanitiser's, so glibc's mallinfo2 reads zero and the resident set holds ASan's quarantine.
#pragma once

#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define RATSIM_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RATSIM_UNDER_ASAN 1
#endif
#endif

#if defined(__SANITIZE_THREAD__)
#define RATSIM_UNDER_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define RATSIM_UNDER_TSAN 1
#endif
#endif

#if defined(RATSIM_UNDER_ASAN) || defined(RATSIM_UNDER_TSAN)
// Bytes the program holds in the sanitiser's heap. From the sanitiser runtime: compiler-rt's
// sanitizer/allocator_interface.h declares it; GCC 12 ships the function but not the header.
extern "C" size_t __sanitizer_get_current_allocated_bytes();
#endif
