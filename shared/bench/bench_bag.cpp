// Record throughput of the bag writer for ~1 MB RgbdFrame slots (384x384 rgb8 + 32FC1), per
// compression, raw slot only and raw + ROS 2 mirror (what bag_recorder writes by default), with
// memcpy of the same slot as the baseline. Writes to a file in $TMPDIR (page cache, no fsync).
//   bench_bag [--benchmark_min_time=2]

#include <benchmark/benchmark.h>
#include <zlib.h>

#include <cstdio>
#include <time.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "msgs/camera.hpp"
#include "shared/bag/bag.hpp"
#include "shared/bag/detail/mcap_codec.hpp"

namespace {

using namespace holo;

constexpr uint32_t kW = 384, kH = 384;

/// CPU seconds of this thread (user + system), for a throughput that a loaded machine does not
/// distort as much as wall time does.
double thread_cpu_s() {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void set_cpu_rate(benchmark::State& state, double cpu_s, double bytes) {
    state.counters["cpu_MB_per_s"] = bytes / cpu_s / 1e6;
    state.counters["wall_MB_per_s"] = benchmark::Counter(bytes / 1e6, benchmark::Counter::kIsRate);
}

/// A camera-like frame: smooth colour with sensor noise, depth of a tilted plane with noise.
bag::mcap::Bytes make_slot(uint32_t frame) {
    msgs::RgbdFrame f{};
    size_t size = msgs::rgbd_frame_size(kW, kH, &f);
    f.header.seq = frame;
    bag::mcap::Bytes b(size);
    std::memcpy(b.data(), &f, sizeof f);
    uint32_t x = 1u + frame;
    for (uint32_t v = 0; v < kH; ++v)
        for (uint32_t u = 0; u < kW; ++u) {
            x = x * 1664525u + 1013904223u;
            int noise = int(x >> 29) - 4;
            uint8_t* c = msgs::plane_row<uint8_t>(b.data(), f.color, v) + 3 * u;
            c[0] = uint8_t(std::clamp(int(u * 255 / kW) + noise, 0, 255));
            c[1] = uint8_t(std::clamp(int(v * 255 / kH) + noise, 0, 255));
            c[2] = uint8_t(std::clamp(128 + noise, 0, 255));
            msgs::plane_row<float>(b.data(), f.depth, v)[u] = 1.5f + 0.002f * u + 0.001f * (x >> 24);
        }
    return b;
}

const std::vector<bag::mcap::Bytes>& slots() {
    static std::vector<bag::mcap::Bytes> s = [] {
        std::vector<bag::mcap::Bytes> v;
        for (uint32_t i = 0; i < 8; ++i) v.push_back(make_slot(i));
        return v;
    }();
    return s;
}

void BM_Memcpy(benchmark::State& state) {
    const auto& s = slots();
    bag::mcap::Bytes dst(s[0].size());
    size_t i = 0;
    double cpu0 = thread_cpu_s();
    for (auto _ : state) {
        std::memcpy(dst.data(), s[i++ % s.size()].data(), dst.size());
        benchmark::DoNotOptimize(dst.data());
        benchmark::ClobberMemory();
    }
    set_cpu_rate(state, thread_cpu_s() - cpu0, double(state.iterations()) * double(dst.size()));
}
BENCHMARK(BM_Memcpy)->UseRealTime();

/// The writer's CRC-32 (libdeflate) against zlib's on one slot: the writer checksums every byte
/// twice, so this bounds the uncompressed recording rate.
void BM_Crc32(benchmark::State& state) {
    const auto& s = slots()[0];
    const bool zlib = state.range(0) != 0;
    uint32_t c = 0;
    double cpu0 = thread_cpu_s();
    for (auto _ : state) {
        c = zlib ? uint32_t(crc32_z(0, s.data(), s.size())) : bag::mcap::crc32(s);
        benchmark::DoNotOptimize(c);
    }
    set_cpu_rate(state, thread_cpu_s() - cpu0, double(state.iterations()) * double(s.size()));
}
BENCHMARK(BM_Crc32)->ArgName("zlib")->Arg(0)->Arg(1)->UseRealTime();

void BM_Record(benchmark::State& state) {
    const auto comp = static_cast<bag::mcap::Compression>(state.range(0));
    const bool ros = state.range(1) != 0;
    const bool background = state.range(2) != 0;
    const auto& s = slots();
    std::string path = (std::filesystem::temp_directory_path() / "holo_bench_bag.mcap").string();
    bag::BagWriter::Options opt;
    opt.mcap.compression = comp;
    opt.ros_mirror = ros;
    opt.mcap.background = background;
    auto w = bag::BagWriter::create(path, opt);
    if (!w) {
        state.SkipWithError(w.error().message.c_str());
        return;
    }
    auto t = (*w)->add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), s[0].size()).value();
    uint64_t i = 0;
    double cpu0 = thread_cpu_s();
    for (auto _ : state) {
        if (!(*w)->write_slot(t, i * 33'000'000, s[i % s.size()])) state.SkipWithError("write failed");
        ++i;
    }
    (void)(*w)->close();
    const double cpu = thread_cpu_s() - cpu0;
    const double file = double((*w)->mcap().bytes_written());
    set_cpu_rate(state, cpu, double(state.iterations()) * double(s[0].size()));
    state.counters["file_bytes_per_slot"] = file / double(state.iterations());
    std::filesystem::remove(path);
}
BENCHMARK(BM_Record)
    ->ArgNames({"compression", "ros_mirror", "background"})
    ->Args({int(bag::mcap::Compression::kNone), 0, 0})
    ->Args({int(bag::mcap::Compression::kLz4), 0, 0})
    ->Args({int(bag::mcap::Compression::kZstd), 0, 0})
    ->Args({int(bag::mcap::Compression::kNone), 1, 0})
    ->Args({int(bag::mcap::Compression::kLz4), 1, 0})
    ->Args({int(bag::mcap::Compression::kZstd), 1, 0})
    ->Args({int(bag::mcap::Compression::kLz4), 1, 1})
    ->Args({int(bag::mcap::Compression::kZstd), 1, 1})
    ->UseRealTime();

/// Playback side: read_slots over a bag of 64 such frames recorded with the mirror (what
/// bag_player does per pass, minus the ring publish): chunk decompression, CRC, record parsing.
void BM_ReadSlots(benchmark::State& state) {
    const auto comp = static_cast<bag::mcap::Compression>(state.range(0));
    const auto& s = slots();
    std::string path = (std::filesystem::temp_directory_path() / "holo_bench_read.mcap").string();
    {
        bag::BagWriter::Options opt;
        opt.mcap.compression = comp;
        auto w = bag::BagWriter::create(path, opt);
        auto t = (*w)->add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), s[0].size()).value();
        for (uint64_t i = 0; i < 64; ++i) (void)(*w)->write_slot(t, i * 33'000'000, s[i % s.size()]);
        (void)(*w)->close();
    }
    auto r = bag::mcap::Reader::open(path);
    if (!r) {
        state.SkipWithError(r.error().message.c_str());
        return;
    }
    double bytes = 0;
    double cpu0 = thread_cpu_s();
    for (auto _ : state) {
        auto ok = bag::read_slots(*r, [&](const bag::SlotMessage& m) {
            bytes += double(m.slot.size());
            benchmark::DoNotOptimize(m.slot.data());
            return true;
        });
        if (!ok) state.SkipWithError("read failed");
    }
    set_cpu_rate(state, thread_cpu_s() - cpu0, bytes);
    std::filesystem::remove(path);
}
BENCHMARK(BM_ReadSlots)
    ->ArgName("compression")
    ->Arg(int(bag::mcap::Compression::kNone))
    ->Arg(int(bag::mcap::Compression::kLz4))
    ->Arg(int(bag::mcap::Compression::kZstd))
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
