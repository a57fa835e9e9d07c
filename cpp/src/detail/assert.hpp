/// @file detail/assert.hpp
/// STRIDEPLAN_ASSERT: programmer-error checks active in Debug builds, compiled out with NDEBUG.
/// Never an exception: a failed assertion aborts.
#pragma once

#include <cstdio>
#include <cstdlib>

#ifdef NDEBUG
#define STRIDEPLAN_ASSERT(cond) ((void)0)
#else
#define STRIDEPLAN_ASSERT(cond)                                                                  \
  ((cond) ? (void)0                                                                              \
          : (std::fprintf(stderr, "strideplan: assertion failed: %s (%s:%d)\n", #cond, __FILE__, \
                          __LINE__),                                                             \
             std::abort()))
#endif
