#pragma once
// A small parallel loop over rows on std::threads (dynamic scheduling in chunks, so rows of uneven
// cost balance). Used by the camera renderer and the path tracer; work is split by row only, so the
// result of a deterministic per-pixel computation does not depend on the thread count.

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace holo::scene {

/// Number of worker threads for `requested` (0 = hardware concurrency).
inline int resolve_threads(int requested) {
    if (requested > 0) return requested;
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Calls fn(row) for every row in [0, rows) on `threads` threads (the calling thread is one of them).
template <typename Fn>
void parallel_rows(int rows, int threads, Fn&& fn, int chunk = 4) {
    threads = std::min(resolve_threads(threads), std::max(rows, 1));
    std::atomic<int> next{0};
    auto worker = [&] {
        for (;;) {
            int r0 = next.fetch_add(chunk);
            if (r0 >= rows) return;
            for (int r = r0; r < std::min(rows, r0 + chunk); ++r) fn(r);
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
}

}  // namespace holo::scene
