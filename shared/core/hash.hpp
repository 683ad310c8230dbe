#pragma once
// Integer hashing for reproducible pseudo-random streams (noise of the sensor model, the path
// tracer's per-pixel seeds).

#include <cstdint>

namespace holo {

/// SplitMix64's finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix; consecutive inputs
/// give statistically independent outputs.
constexpr uint64_t splitmix(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

}  // namespace holo
