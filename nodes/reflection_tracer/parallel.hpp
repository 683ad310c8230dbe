#pragma once
// The tracer's kernels loop over rows, 8 rows a chunk unless a kernel says otherwise; `threads` is
// the node's `threads` parameter (>= 1). With oneTBB (HOLO_RT_TBB, the library Embree already
// runs on) the chunks go to a task arena of `threads` slots whose worker threads stay alive
// between calls; without it, to the project's row-parallel loop (shared/core/parallel.hpp),
// which starts and joins its threads on every call (about twelve calls per frame of ours).
// Work is split by row only, so a deterministic per-row computation gives the same result
// either way and for any thread count.

#include <array>
#include <memory>
#include <mutex>
#include <utility>

#include "shared/core/parallel.hpp"

#if defined(HOLO_RT_TBB)
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#endif

namespace holo::rt {

#if defined(HOLO_RT_TBB)
/// The arena of `threads` slots (one per thread count asked for, made on first use).
inline tbb::task_arena& arena_of(int threads) {
    static std::mutex m;
    static std::array<std::unique_ptr<tbb::task_arena>, 65> arenas;
    std::lock_guard<std::mutex> lock(m);
    auto& a = arenas[size_t(std::clamp(threads, 1, 64))];
    if (!a) a = std::make_unique<tbb::task_arena>(std::clamp(threads, 1, 64));
    return *a;
}
#endif

template <typename Fn>
void parallel_for(int n, int threads, Fn&& fn, int chunk = 8) {
#if defined(HOLO_RT_TBB)
    threads = resolve_threads(threads);
    if (threads <= 1 || n <= chunk) {
        for (int i = 0; i < n; ++i) fn(i);
        return;
    }
    arena_of(threads).execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, n, size_t(std::max(chunk, 1))),
                          [&](const tbb::blocked_range<int>& r) {
                              for (int i = r.begin(); i < r.end(); ++i) fn(i);
                          },
                          tbb::simple_partitioner());
    });
#else
    holo::parallel_rows(n, threads, std::forward<Fn>(fn), chunk);
#endif
}

}  // namespace holo::rt
