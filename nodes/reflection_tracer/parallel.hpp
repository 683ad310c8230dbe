#pragma once
// The tracer's kernels loop over rows with the project's row-parallel loop
// (shared/core/parallel.hpp), 8 rows a chunk unless a kernel says otherwise; `threads` is the
// node's `threads` parameter (>= 1).

#include <utility>

#include "shared/core/parallel.hpp"

namespace holo::rt {

template <typename Fn>
void parallel_for(int n, int threads, Fn&& fn, int chunk = 8) {
    holo::parallel_rows(n, threads, std::forward<Fn>(fn), chunk);
}

}  // namespace holo::rt
