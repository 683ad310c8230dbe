#pragma once
// Row-parallel loops over a fixed number of threads (the machine has 2 cores; no pool needed for
// a handful of loops per frame).

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace holo::rt {

/// Calls fn(i) for i in [0, n) from `threads` threads, rows handed out in chunks.
template <typename Fn>
void parallel_for(int n, int threads, Fn&& fn, int chunk = 8) {
    if (threads <= 1 || n <= chunk) {
        for (int i = 0; i < n; ++i) fn(i);
        return;
    }
    std::atomic<int> next{0};
    auto work = [&] {
        for (;;) {
            int b = next.fetch_add(chunk);
            if (b >= n) return;
            int e = std::min(b + chunk, n);
            for (int i = b; i < e; ++i) fn(i);
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
}

}  // namespace holo::rt
