// bench_foxglove_encode: what foxglove_bridge spends converting one frame, by what clients
// subscribe to: the tracer's HdrViews at 4 x 512^2 (13.6 MB slot) and a 640 x 360 ForegroundFrame.
//
//   bench_foxglove_encode [--frames N]
//
// Prints the median and the best wall time per frame (ms) of channels::encode over N frames
// (default 30), and the median thread CPU time (what a loaded machine does not inflate), for: every channel; the four 32FC3 views only (the mirror copies all planes); the four
// rgb8 previews only; one preview only.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "msgs/foreground.hpp"
#include "msgs/render.hpp"
#include "nodes/foxglove_bridge/channels.hpp"

using namespace holo;

namespace {

double cpu_ms() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) / 1e6;
}

std::vector<uint8_t> views_slot() {
    msgs::HdrViews m{};
    const size_t size = msgs::hdr_views_size(512, 512, &m);
    std::vector<uint8_t> b(size);
    std::memcpy(b.data(), &m, sizeof m);
    uint32_t x = 1;
    for (size_t i = (sizeof m + 3) & ~size_t{3}; i + 4 <= size; i += 4) {
        x = x * 1664525u + 1013904223u;
        const float f = float(x >> 8) / float(1 << 23);
        std::memcpy(b.data() + i, &f, 4);
    }
    return b;
}

void run(const char* what, const bag::SlotType& t, const std::vector<uint8_t>& slot, uint64_t wanted, int frames) {
    std::vector<foxglove::Bytes> out;
    std::vector<double> ms, cpu;
    size_t bytes = 0;
    for (int i = 0; i < frames; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_ms();
        auto r = foxglove::encode(t, slot, out, foxglove::PreviewOptions{}, wanted);
        cpu.push_back(cpu_ms() - c0);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (!r) {
            std::printf("%s: %s\n", what, r.error().message.c_str());
            return;
        }
        bytes = 0;
        for (const auto& o : out) bytes += o.size();
    }
    std::sort(ms.begin(), ms.end());
    std::sort(cpu.begin(), cpu.end());
    std::printf("%-34s wall median %7.2f ms  best %7.2f ms  cpu median %7.2f ms  %6.2f MB out\n", what,
                ms[ms.size() / 2], ms.front(), cpu[cpu.size() / 2], double(bytes) / 1e6);
}

}  // namespace

int main(int argc, char** argv) {
    int frames = 30;
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == "--frames") frames = std::max(1, std::atoi(argv[i + 1]));
    const auto views = views_slot();
    const auto vt = bag::slot_type_of<msgs::HdrViews>();
    run("HdrViews 4x512^2: every channel", vt, views, ~uint64_t{0}, frames);
    run("HdrViews: the four 32FC3 views", vt, views, 0xF, frames);
    run("HdrViews: the four rgb8 previews", vt, views, 0xF00, frames);
    run("HdrViews: one rgb8 preview", vt, views, 0x100, frames);

    msgs::ForegroundFrame f{};
    const size_t size = msgs::foreground_frame_size(640, 360, &f);
    std::vector<uint8_t> fg(size, 7);
    std::memcpy(fg.data(), &f, sizeof f);
    run("ForegroundFrame 640x360: all", bag::slot_type_of<msgs::ForegroundFrame>(), fg, ~uint64_t{0}, frames);
    return 0;
}
