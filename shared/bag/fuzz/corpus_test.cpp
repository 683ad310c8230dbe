// Replays the fuzz seed corpus through the reader, plus deterministic mutations of every seed
// (truncation at many lengths, single-bit flips, length fields set to huge values), with any
// compiler: the part of fuzzing that runs on every build. Under HOLO_SANITIZE=address it also
// catches out-of-bounds reads the way the libFuzzer target does.

#include <gtest/gtest.h>

#include <filesystem>

#include "shared/bag/fuzz/fuzz_one.hpp"
#include "shared/bag/test_util.hpp"

namespace holo::bag {
namespace {

std::vector<mcap::Bytes> seeds() {
    std::vector<mcap::Bytes> out;
    for (const auto& e : std::filesystem::directory_iterator(HOLO_SOURCE_DIR "/shared/bag/fuzz/corpus"))
        out.push_back(testing::read_file(e.path().string()));
    return out;
}

TEST(BagFuzzCorpus, SeedsAreValidBags) {
    auto s = seeds();
    ASSERT_GE(s.size(), 3u);
    for (const auto& b : s) {
        auto r = mcap::Reader::from_memory(b);
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_TRUE(r->verify().ok());
        fuzz::fuzz_one(b.data(), b.size());
    }
}

TEST(BagFuzzCorpus, MutatedSeedsNeverCrash) {
    uint64_t runs = 0;
    for (const auto& seed : seeds()) {
        const size_t step = std::max<size_t>(1, seed.size() / 97);
        for (size_t n = 0; n < seed.size(); n += step) {
            mcap::Bytes cut(seed.begin(), seed.begin() + n);
            fuzz::fuzz_one(cut.data(), cut.size());
            ++runs;
        }
        uint64_t x = 0x9E3779B97F4A7C15ull;
        for (int k = 0; k < 300; ++k) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            mcap::Bytes m = seed;
            m[x % m.size()] ^= uint8_t(1u << (x >> 40) % 8);
            fuzz::fuzz_one(m.data(), m.size());
            // A length/size field blown up: 8 bytes of 0xff somewhere.
            mcap::Bytes big = seed;
            size_t at = (x >> 20) % (big.size() - 8);
            std::memset(big.data() + at, 0xff, 8);
            fuzz::fuzz_one(big.data(), big.size());
            runs += 2;
        }
    }
    EXPECT_GT(runs, 1000u);
}

}  // namespace
}  // namespace holo::bag
