#pragma once
// Whole reads and writes on a file descriptor (a pipe, a socket, a file): loop over short
// transfers and EINTR, so a caller sees all the bytes or a failure.

#include <unistd.h>

#include <cerrno>
#include <cstddef>

namespace holo::fdio {

/// Reads exactly `n` bytes into `dst`; false on end of file or an error (errno says which).
inline bool read_all(int fd, void* dst, size_t n) {
    auto* p = static_cast<char*>(dst);
    while (n > 0) {
        const ssize_t r = ::read(fd, p, n);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return false;
        p += r;
        n -= size_t(r);
    }
    return true;
}

/// Writes all `n` bytes of `src`; false on an error (errno says which).
inline bool write_all(int fd, const void* src, size_t n) {
    const auto* p = static_cast<const char*>(src);
    while (n > 0) {
        const ssize_t r = ::write(fd, p, n);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return false;
        p += r;
        n -= size_t(r);
    }
    return true;
}

}  // namespace holo::fdio
