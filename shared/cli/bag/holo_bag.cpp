// holo-bag: the `holo bag` verb.
//   holo bag record -o FILE.mcap [options] TOPIC...|-a  runs the bag_recorder node (-a: every
//                                                      ring of the prefix; --duration S: stop after S s)
//   holo bag play FILE.mcap [options]                  runs the bag_player node
//   holo bag info FILE.mcap [--verify]                 prints the summary (and checks every CRC/index)
//   holo bag recover BROKEN.mcap -o FIXED.mcap         rebuilds a cut-off recording
//   holo bag export IN.mcap OUT.mcap                   writes the ros2-profile bag of an x-holo bag
// record and play exec the node executables next to this one, so a bag recorded by hand and one
// recorded from a launch file are made by the same code (record --duration runs the recorder as a
// child instead, and stops it with SIGTERM when the time is up, so it closes the bag as on Ctrl-C).
// Exit codes: those of the node for record and play; 0 done, 1 a bad or unreadable bag for info,
// recover and export; 2 a usage error.

#include <limits.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "shared/bag/bag.hpp"
#include "shared/bag/recover.hpp"
#include "shared/bag/ros2_bag.hpp"
#include "shared/cli/common/args.hpp"
#include "shared/launch/control.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"

namespace {

using namespace holo::bag;

constexpr const char* kFooter =
    "--prefix: the shm prefix of the rings (default $HOLO_SHM_PREFIX, else \"holo\"); a running\n"
    "launch uses its launch name (holo launch launch/demo.yaml -> --prefix demo). record -a without\n"
    "--prefix or $HOLO_SHM_PREFIX records the rings of the only running launch.";

int usage_error(const std::string& msg) {
    std::fprintf(stderr, "holo bag: %s\nrun 'holo bag --help' for the usage\n", msg.c_str());
    return holo::cli::kExitUsage;
}

std::string sibling(const std::string& exe) {
    char buf[PATH_MAX];
    ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return exe;
    std::string self(buf, n);
    return self.substr(0, self.rfind('/') + 1) + exe;
}

std::string yaml_list(const std::vector<std::string>& items) {
    std::string s = "[";
    for (size_t i = 0; i < items.size(); ++i) s += (i ? ", \"" : "\"") + items[i] + "\"";
    return s + "]";
}

int exec_node(const std::string& exe, std::vector<std::string> args) {
    std::string path = sibling(exe);
    args.insert(args.begin(), path);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(path.c_str(), argv.data());
    std::fprintf(stderr, "holo bag: cannot run %s: %s\n", path.c_str(), std::strerror(errno));
    return 127;
}

struct RecordArgs {
    std::string output, compression, profile, chunk_size, launch_file, prefix;
    bool lockstep = false, no_ros = false, background = false, all = false;
    double duration = 0;
    std::vector<std::string> attach, topics;
};

/// The prefix `record -a` lists: --prefix, else $HOLO_SHM_PREFIX, else the only running launch's.
holo::Result<std::string> record_prefix(const RecordArgs& r) {
    if (!r.prefix.empty()) return r.prefix;
    if (const char* env = std::getenv("HOLO_SHM_PREFIX"); env && *env) return std::string(env);
    auto socket = holo::launch::select_socket("", "");
    if (!socket) return holo::make_error("-a needs the rings' prefix: pass --prefix P ({})", socket.error().message);
    auto reply = holo::launch::request(*socket, "info", 5.0);
    if (!reply) return reply.error();
    std::istringstream in(reply->text);
    for (std::string k, v; in >> k >> v;)
        if (k == "prefix") return v;
    return holo::make_error("{}: the launcher did not say its prefix", *socket);
}

std::atomic<int> g_stop_signal{0};
void on_stop_signal(int sig) { g_stop_signal = sig; }

/// The recorder as a child, stopped with SIGTERM after `duration_s` (or when this process gets
/// SIGINT/SIGTERM); its exit status is ours.
int record_for(std::vector<std::string> argv, double duration_s) {
    holo::process::SpawnOptions so;
    so.argv = std::move(argv);
    so.new_process_group = true;  // a terminal's Ctrl-C comes here and is passed on as SIGTERM
    sigset_t mask;  // blocked across exec: run_node unblocks them once its handlers are in place
    sigemptyset(&mask);
    sigaddset(&mask, SIGTERM);
    sigaddset(&mask, SIGINT);
    so.signal_mask = mask;
    so.stop_grace = std::chrono::seconds(60);
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    auto child = holo::process::spawn(so);
    if (!child) {
        std::fprintf(stderr, "holo bag record: %s\n", child.error().message.c_str());
        return 1;
    }
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
    while (std::chrono::steady_clock::now() < end && !g_stop_signal) {
        const auto st = child->wait_for(std::chrono::milliseconds(100));
        if (!st.running()) return st.shell_code();
    }
    // The recorder closes the bag (summary, indexes) on SIGTERM; a minute is plenty for that.
    const auto st = child->terminate(std::chrono::seconds(60));
    return st.shell_code();
}

int record(const RecordArgs& r) {
    std::vector<std::string> node = {"--name", "bag_recorder"}, topics = r.topics;
    if (!r.compression.empty()) node.push_back("compression:=" + r.compression);
    if (!r.profile.empty()) node.push_back("profile:=" + r.profile);
    if (!r.chunk_size.empty()) node.push_back("chunk_size:=" + r.chunk_size);
    if (r.lockstep) node.push_back("lockstep:=true");
    if (r.no_ros) node.push_back("ros_mirror:=false");
    if (r.background) node.push_back("background:=true");
    if (!r.launch_file.empty()) node.push_back("launch_file:=" + r.launch_file);
    std::string prefix = r.prefix;
    if (r.all) {
        if (!topics.empty()) return usage_error("record: -a records every topic; name topics or pass -a, not both");
        auto p = record_prefix(r);
        if (!p) {
            std::fprintf(stderr, "holo bag record: %s\n", p.error().message.c_str());
            return 1;
        }
        prefix = *p;
        auto listed = holo::ring::list_topics(prefix);
        if (!listed) {
            std::fprintf(stderr, "holo bag record: %s\n", listed.error().message.c_str());
            return 1;
        }
        for (const auto& t : *listed) topics.push_back(t.topic);
        if (topics.empty()) {
            std::fprintf(stderr, "holo bag record: -a: no rings with prefix '%s' (is the launch running?)\n",
                         prefix.c_str());
            return 1;
        }
        std::fprintf(stderr, "holo bag record: -a: %zu topics of prefix '%s'\n", topics.size(), prefix.c_str());
    }
    if (topics.empty()) return usage_error("record needs at least one topic (or -a)");
    if (!prefix.empty()) node.insert(node.end(), {"--prefix", prefix});
    node.push_back("output:=" + r.output);
    node.push_back("topics:=" + yaml_list(topics));
    if (!r.attach.empty()) node.push_back("attach:=" + yaml_list(r.attach));
    if (r.duration > 0) {
        node.insert(node.begin(), sibling("holo_bag_recorder"));
        return record_for(std::move(node), r.duration);
    }
    return exec_node("holo_bag_recorder", node);
}

struct PlayArgs {
    std::string input, rate, start, wait_for_readers, prefix;
    bool loop = false, lockstep = false;
    std::vector<std::string> remaps, topics;
};

int play(const PlayArgs& p) {
    std::vector<std::string> node = {"--name", "bag_player"};
    if (!p.rate.empty()) node.push_back("rate:=" + p.rate);
    if (p.loop) node.push_back("loop:=true");
    if (!p.start.empty()) node.push_back("start_s:=" + p.start);
    if (p.lockstep) node.push_back("lockstep:=true");
    if (!p.wait_for_readers.empty()) node.push_back("wait_for_readers:=" + p.wait_for_readers);
    if (!p.prefix.empty()) node.insert(node.end(), {"--prefix", p.prefix});
    node.push_back("input:=" + p.input);
    if (!p.remaps.empty()) node.push_back("remap:=" + yaml_list(p.remaps));
    if (!p.topics.empty()) node.push_back("topics:=" + yaml_list(p.topics));
    return exec_node("holo_bag_player", node);
}

int info(const std::string& path, bool verify) {
    auto r = mcap::Reader::open(path);
    if (!r) {
        std::fprintf(stderr, "holo bag info: %s\n", r.error().message.c_str());
        return 1;
    }
    const mcap::Summary& s = r->summary();
    std::printf("file:        %s (%llu bytes)\n", path.c_str(), (unsigned long long)r->file_size());
    std::printf("profile:     %s   library: %s\n", r->header().profile.c_str(), r->header().library.c_str());
    if (s.statistics) {
        const auto& st = *s.statistics;
        double dur = (st.message_end_time - st.message_start_time) * 1e-9;
        std::printf("messages:    %llu in %u chunk(s), %.3f s (log time %llu .. %llu ns)\n",
                    (unsigned long long)st.message_count, st.chunk_count, dur,
                    (unsigned long long)st.message_start_time, (unsigned long long)st.message_end_time);
    }
    std::map<std::string, uint64_t> comp;
    uint64_t packed = 0, unpacked = 0;
    for (const auto& ci : s.chunk_indexes) {
        ++comp[ci.compression.empty() ? "none" : ci.compression];
        packed += ci.compressed_size;
        unpacked += ci.uncompressed_size;
    }
    for (const auto& [c, n] : comp)
        std::printf("compression: %s x%llu (%llu -> %llu bytes)\n", c.c_str(), (unsigned long long)n,
                    (unsigned long long)unpacked, (unsigned long long)packed);
    std::printf("channels:\n");
    for (const auto& [id, ch] : s.channels) {
        uint64_t n = 0;
        if (s.statistics && s.statistics->channel_message_counts.count(id))
            n = s.statistics->channel_message_counts.at(id);
        std::string schema = s.schemas.count(ch.schema_id) ? s.schemas.at(ch.schema_id).name : "";
        std::printf("  %3u %-36s %7llu msgs  %-12s %s\n", id, ch.topic.c_str(), (unsigned long long)n,
                    ch.message_encoding.c_str(), schema.c_str());
    }
    if (auto att = r->attachments(); att.ok()) {
        for (const auto& x : att.value())
            std::printf("attachment:  %s (%s, %zu bytes)\n", x.name.c_str(), x.content_type.c_str(), x.data.size());
    } else {
        std::fprintf(stderr, "holo bag info: %s\n", att.error().message.c_str());
        return 1;
    }
    if (auto md = r->metadata(); md.ok()) {
        for (const auto& m : md.value()) {
            std::printf("metadata:    %s\n", m.name.c_str());
            for (const auto& [k, v] : m.metadata) std::printf("    %s: %s\n", k.c_str(), v.c_str());
        }
    }
    if (verify) {
        auto v = r->verify();
        if (!v) {
            std::printf("verify:      FAILED: %s\n", v.error().message.c_str());
            return 1;
        }
        std::printf("verify:      ok\n  checked:     %s\n", v->checked().c_str());
        if (const std::string missing = v->not_checked(); !missing.empty())
            std::printf("  not checked: %s\n", missing.c_str());
    }
    return 0;
}

int recover_cmd(const std::string& in, const std::string& out, const std::string& compression) {
    std::optional<mcap::Compression> comp;
    if (!compression.empty()) {
        auto c = mcap::parse_compression(compression);
        if (!c) return usage_error(c.error().message);
        comp = c.value();
    }
    auto r = recover(in, out, comp);
    if (!r) {
        std::fprintf(stderr, "holo bag recover: %s\n", r.error().message.c_str());
        return 1;
    }
    std::printf("recovered %llu messages in %llu chunk(s), %llu attachment(s), %llu metadata into %s\n",
                (unsigned long long)r->messages, (unsigned long long)r->chunks_kept,
                (unsigned long long)r->attachments, (unsigned long long)r->metadata, out.c_str());
    if (r->chunks_dropped)
        std::printf("dropped %llu damaged chunk(s)\n", (unsigned long long)r->chunks_dropped);
    if (!r->had_data_end)
        std::printf("the input stopped after byte %llu (%llu trailing bytes dropped%s%s)\n",
                    (unsigned long long)r->bytes_scanned, (unsigned long long)r->bytes_dropped,
                    r->stop_reason.empty() ? "" : ": ", r->stop_reason.c_str());
    return 0;
}

int export_cmd(const std::vector<std::string>& files, const std::string& compression, int64_t wall_offset_ns,
               bool has_offset) {
    ExportOptions o;
    if (!compression.empty()) {
        auto c = mcap::parse_compression(compression);
        if (!c) return usage_error(c.error().message);
        o.compression = c.value();
    }
    if (has_offset) o.wall_offset_ns = wall_offset_ns;
    if (files.size() != 2) return usage_error("export needs IN.mcap OUT.mcap");  // CLI11 fills a pair short
    auto r = export_ros2(files[0], files[1], o);
    if (!r) {
        std::fprintf(stderr, "holo bag export: %s\n", r.error().message.c_str());
        return 1;
    }
    std::printf("exported %llu slots as %llu ROS 2 messages (%llu /tf_static, %llu /tf) into %s (profile ros2)\n",
                (unsigned long long)r->slots, (unsigned long long)r->messages, (unsigned long long)r->tf_static,
                (unsigned long long)r->tf, files[1].c_str());
    std::printf("wall clock = monotonic + %.6f s, %s\n", r->wall_offset_ns * 1e-9, r->clock_source.c_str());
    for (const auto& [topic, st] : r->topics) {
        std::printf("  %-28s %7llu slots -> %7llu msgs", topic.c_str(), (unsigned long long)st.slots,
                    (unsigned long long)st.messages);
        if (st.nan_pixels) std::printf(", %llu unknown depth px as NaN", (unsigned long long)st.nan_pixels);
        if (st.no_ros_type) std::printf(", left out (no ROS 2 type)");
        if (st.malformed) std::printf(", %llu malformed", (unsigned long long)st.malformed);
        if (st.no_pose) std::printf(", %llu poses not rigid", (unsigned long long)st.no_pose);
        std::printf("\n");
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Record, play, inspect, verify, recover and export MCAP bags of ring topics (docs/bag_format.md).",
                 "holo bag"};
    holo::cli::configure(app);
    app.footer(kFooter);
    app.require_subcommand(1);

    RecordArgs r;
    auto* rec = holo::cli::add_verb(app, "record", "record ring topics into an MCAP bag (the bag_recorder node)");
    rec->add_option("-o,--output", r.output, "the bag to write")->required()->type_name("FILE.mcap");
    rec->add_option("TOPICS", r.topics, "the ring topics to record")->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    rec->add_flag("-a,--all", r.all, "every ring of the prefix (a running launch's topics)");
    rec->add_option("--duration", r.duration, "stop after S seconds (the bag is closed as on Ctrl-C)")
        ->check(holo::cli::positive_seconds());
    rec->add_option("--profile", r.profile, "x-holo (raw slots and ROS 2 copies) or ros2 (only ROS 2 messages, cdr, "
                                            "wall-clock stamps, /tf_static, /tf: for ros2 bag play)")
        ->check(CLI::IsMember({"x-holo", "ros2"}));
    rec->add_option("--compression", r.compression, "chunk compression")->check(CLI::IsMember({"none", "lz4", "zstd"}));
    rec->add_option("--chunk-size", r.chunk_size, "bytes per chunk (a number or 4MiB)")->type_name("BYTES");
    rec->add_flag("--lockstep", r.lockstep, "read every frame (the writer waits for the recorder)");
    rec->add_flag("--no-ros", r.no_ros, "raw slots only, no ROS 2 copies");
    rec->add_flag("--background", r.background, "also record the exhibit's background frames");
    rec->add_option("--attach", r.attach, "a file stored in the bag as an attachment (repeatable)")
        ->type_name("FILE")
        ->allow_extra_args(false)  // one file per --attach: the words after it are topics
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    rec->add_option("--launch", r.launch_file, "the launch file, stored in the bag")->type_name("FILE");
    rec->add_option("--prefix", r.prefix, "the rings' shm prefix")->type_name("P");

    PlayArgs p;
    auto* play_cmd = holo::cli::add_verb(app, "play", "publish a bag's topics into rings (the bag_player node)");
    play_cmd->add_option("FILE", p.input, "the bag")->required();
    play_cmd->add_option("--rate", p.rate, "playback speed factor")->check(holo::cli::positive_number());
    play_cmd->add_flag("--loop", p.loop, "start again at the end");
    play_cmd->add_option("--start", p.start, "skip the first S seconds")->check(holo::cli::nonnegative_seconds());
    play_cmd->add_flag("--lockstep", p.lockstep, "wait for every reader of each frame (deterministic replay)");
    play_cmd->add_option("--remap", p.remaps, "publish topic `from` as `to` (repeatable)")
        ->check(holo::cli::assignment())
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->type_name("FROM:=TO");
    play_cmd->add_option("--topics", p.topics, "only these topics")
        ->type_name("T...")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    play_cmd->add_option("--wait-for-readers", p.wait_for_readers, "wait until N readers attached before playing")
        ->check(holo::cli::positive_count())
        ->type_name("N");
    play_cmd->add_option("--prefix", p.prefix, "the rings' shm prefix")->type_name("P");

    std::string path;
    bool verify = false;
    auto* info_cmd = holo::cli::add_verb(app, "info", "a bag's summary: profile, messages, channels, attachments");
    info_cmd->add_option("FILE", path, "the bag")->required();
    info_cmd->add_flag("--verify", verify, "check every CRC and index the file has, and say which it lacks");

    std::string out, compression;
    auto* rec_cmd = holo::cli::add_verb(app, "recover", "rebuild a cut-off recording");
    rec_cmd->add_option("BROKEN", path, "the damaged bag")->required()->type_name("BROKEN.mcap");
    rec_cmd->add_option("-o,--output", out, "the bag to write")->required()->type_name("FIXED.mcap");
    rec_cmd->add_option("--compression", compression, "chunk compression")
        ->check(CLI::IsMember({"none", "lz4", "zstd"}));

    std::vector<std::string> files;
    int64_t wall_offset_ns = 0;
    auto* exp_cmd = holo::cli::add_verb(app, "export", "the ros2-profile bag (as record --profile ros2 writes) of an "
                                                        "x-holo bag");
    exp_cmd->add_option("FILES", files, "IN.mcap OUT.mcap")->required()->expected(2);
    exp_cmd->add_option("--compression", compression, "chunk compression")
        ->check(CLI::IsMember({"none", "lz4", "zstd"}));
    auto* offset = exp_cmd->add_option("--wall-offset-ns", wall_offset_ns, "wall clock minus monotonic clock, ns "
                                                                           "(default: the bag's own)");

    if (auto code = holo::cli::parse(app, argc, argv)) return *code;
    if (*rec) return record(r);
    if (*play_cmd) return play(p);
    if (*info_cmd) return info(path, verify);
    if (*rec_cmd) return recover_cmd(path, out, compression);
    return export_cmd(files, compression, wall_offset_ns, offset->count() > 0);
}
