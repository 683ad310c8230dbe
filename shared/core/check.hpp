#pragma once
// Broken invariants abort with the values and file:line (the first of the four kinds of failure;
// bad configuration and bad frames are handled by Result and by the node's drop policy instead).

#include <cstdio>
#include <cstdlib>

#define HOLO_CHECK(cond, ...)                                                          \
    do {                                                                               \
        if (!(cond)) [[unlikely]] {                                                    \
            std::fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            std::fprintf(stderr, __VA_ARGS__);                                         \
            std::fputc('\n', stderr);                                                  \
            std::abort();                                                              \
        }                                                                              \
    } while (0)
