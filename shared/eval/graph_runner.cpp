#include "shared/eval/graph_runner.hpp"

#include <csignal>
#include <thread>

#include "shared/eval/process.hpp"
#include "shared/ring/ring.hpp"

namespace holo::eval {
namespace {

using namespace std::chrono_literals;

struct TimingReader {
    std::string topic;
    ring::TypedReader<msgs::NodeTiming> reader;
};

// Attaches (live) to every NodeTiming ring of the prefix not attached yet.
void attach_timing_readers(const std::string& prefix, std::vector<TimingReader>& readers) {
    auto topics = ring::list_topics(prefix);
    if (!topics) return;
    for (const auto& t : *topics) {
        if (t.type.name != msgs::NodeTiming::kTypeName) continue;
        bool have = false;
        for (const auto& r : readers) have |= r.topic == t.topic;
        if (have) continue;
        auto r = ring::TypedReader<msgs::NodeTiming>::open(prefix, t.topic, ring::Mode::kLive);
        if (r) readers.push_back({t.topic, std::move(r).value()});
    }
}

void drain(std::vector<TimingReader>& readers, std::vector<TimingRecord>& out) {
    for (auto& r : readers) {
        while (auto s = r.reader.wait(0ns)) out.push_back({r.topic, s->msg()});
    }
}

}  // namespace

Result<GraphResult> run_graph(const GraphRun& run) {
    std::vector<std::string> argv = {run.holo_launch.string(), run.launch_file.string()};
    argv.insert(argv.end(), run.args.begin(), run.args.end());
    argv.insert(argv.end(), {"--prefix", run.prefix, "--name", run.prefix});
    auto child = Child::spawn(argv, run.log);
    if (!child) return child.error();
    auto fail = [&](const std::string& what) -> Error {
        if (run.before_stop) run.before_stop(run.prefix);
        child->stop(SIGINT, 10s);
        return make_error("{} (launch {}); log {}:\n{}", what, run.launch_file.string(),
                          run.log.string(), tail_of(run.log, 12));
    };

    const auto start = std::chrono::steady_clock::now();
    std::optional<ring::Reader> views;
    while (!views) {
        auto r = ring::Reader::open(run.prefix, run.views_topic, ring::type_id<msgs::HdrViews>(),
                                    ring::Mode::kLockstep);
        if (r) {
            views.emplace(std::move(r).value());
            break;
        }
        if (child->exited())
            return fail(fmt::format("holo-launch exited with {} before {} appeared",
                                    child->exit_code(), run.views_topic));
        if (std::chrono::steady_clock::now() - start > run.attach_timeout)
            return fail(fmt::format("ring {} did not appear: {}", run.views_topic, r.error().message));
        std::this_thread::sleep_for(20ms);
    }

    GraphResult out;
    std::vector<TimingReader> timing;
    auto last_scan = std::chrono::steady_clock::now() - 1h;
    uint64_t newest = 0;
    bool any = false;
    while (!any || newest < run.last_seq) {
        auto now = std::chrono::steady_clock::now();
        if (now - start > run.timeout)
            return fail(fmt::format("timeout after {} s at frame {} of {}", run.timeout.count(),
                                    newest, run.last_seq));
        if (now - last_scan > 500ms) {  // nodes create their timing rings as they start
            attach_timing_readers(run.prefix, timing);
            last_scan = now;
        }
        drain(timing, out.timings);
        auto s = views->wait(50ms);
        if (!s) {
            if (child->exited())
                return fail(fmt::format("holo-launch exited with {} at frame {} of {}",
                                        child->exit_code(), newest, run.last_seq));
            continue;
        }
        if (s->size() < sizeof(msgs::HdrViews)) continue;
        msgs::HdrViews h;
        std::memcpy(&h, s->data().data(), sizeof(h));
        newest = h.header.seq;
        any = true;
        out.delivered.push_back(h.header.seq);
        out.publish_ns.push_back(s->publish_ns());
        if (run.wanted.count(h.header.seq)) {
            auto vs = views_from_message(s->data().data(), s->size());
            if (!vs) return fail(vs.error().message);
            out.views[h.header.seq] = std::move(vs).value();
        }
        s->release();
        if (run.on_frame) run.on_frame(h.header.seq);
        if (run.on_frame_action) run.on_frame_action(h.header.seq, run.prefix);
    }
    // Let the timings of the last frame arrive, then stop cleanly.
    std::this_thread::sleep_for(100ms);
    drain(timing, out.timings);
    out.views_missed = views->missed();
    for (auto& t : timing) out.timing_missed += t.reader.raw().missed();
    views.reset();
    timing.clear();
    if (run.before_stop) run.before_stop(run.prefix);
    out.launch_exit = child->stop(SIGINT, 15s);
    return out;
}

}  // namespace holo::eval
