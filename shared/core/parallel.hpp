#pragma once
// The one row-parallel loop of the project: rows handed out in chunks (dynamic scheduling, so rows
// of uneven cost balance) to `threads` std::threads, the calling thread being one of them. Work is
// split by row only, so a deterministic per-pixel computation gives the same result for any thread
// count. Used by the camera renderer, the path tracer and the reflection tracer's kernels; nodes
// whose loops are OpenCV's use cv::parallel_for_ instead.

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace holo {

/// Number of worker threads for `requested` (0 or less = hardware concurrency).
inline int resolve_threads(int requested) {
    if (requested > 0) return requested;
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Calls fn(row) for every row in [0, rows) on `threads` threads (resolve_threads), `chunk` rows
/// at a time; on the calling thread alone when one thread is asked for or the rows fit one chunk.
template <typename Fn>
void parallel_rows(int rows, int threads, Fn&& fn, int chunk = 4) {
    threads = std::min(resolve_threads(threads), std::max(rows, 1));
    if (threads <= 1 || rows <= chunk) {
        for (int r = 0; r < rows; ++r) fn(r);
        return;
    }
    std::atomic<int> next{0};
    auto worker = [&] {
        for (;;) {
            const int r0 = next.fetch_add(chunk);
            if (r0 >= rows) return;
            for (int r = r0; r < std::min(rows, r0 + chunk); ++r) fn(r);
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
}

}  // namespace holo
