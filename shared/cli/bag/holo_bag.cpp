// holo-bag: the `holo bag` verb.
//   holo bag record -o FILE.mcap [options] TOPIC...    runs the bag_recorder node
//   holo bag play FILE.mcap [options]                  runs the bag_player node
//   holo bag info FILE.mcap [--verify]                 prints the summary (and checks every CRC/index)
//   holo bag recover BROKEN.mcap -o FIXED.mcap         rebuilds a cut-off recording
//   holo bag export IN.mcap OUT.mcap                   writes the ros2-profile bag of an x-holo bag
// record and play exec the node executables next to this one, so a bag recorded by hand and one
// recorded from a launch file are made by the same code.

#include <limits.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "shared/bag/bag.hpp"
#include "shared/bag/recover.hpp"
#include "shared/bag/ros2_bag.hpp"

namespace {

using namespace holo::bag;

constexpr const char* kUsage =
    "usage:\n"
    "  holo bag record -o FILE.mcap [--profile x-holo|ros2] [--compression none|lz4|zstd]\n"
    "                  [--chunk-size BYTES] [--lockstep] [--no-ros] [--background] [--attach FILE]...\n"
    "                  [--launch FILE] [--prefix P] TOPIC...\n"
    "                  --profile ros2: only ROS 2 messages (cdr), wall-clock stamps, /tf_static, /tf,\n"
    "                  for ros2 bag play; such a bag does not replay with holo bag play\n"
    "  holo bag play FILE.mcap [--rate R] [--loop] [--start S] [--lockstep] [--remap from:=to]...\n"
    "                  [--topics T...] [--wait-for-readers N] [--prefix P]\n"
    "  holo bag info FILE.mcap [--verify]      --verify: every CRC and index the file has, and which it lacks\n"
    "  holo bag recover BROKEN.mcap -o FIXED.mcap [--compression none|lz4|zstd]\n"
    "  holo bag export IN.mcap OUT.mcap [--compression none|lz4|zstd] [--wall-offset-ns N]\n"
    "                  the ros2-profile bag (as record --profile ros2 writes) of an x-holo bag\n"
    "--prefix: the shm prefix of the rings (default $HOLO_SHM_PREFIX, else \"holo\"); a running\n"
    "launch uses its launch name (holo launch launch/demo.yaml -> --prefix demo).\n";

int usage_error(const std::string& msg) {
    std::fprintf(stderr, "holo bag: %s\n%s", msg.c_str(), kUsage);
    return 2;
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

int record(std::vector<std::string> a) {
    std::vector<std::string> node = {"--name", "bag_recorder"}, topics, attach;
    std::string output;
    for (size_t i = 0; i < a.size(); ++i) {
        auto next = [&](const char* what) -> std::string {
            if (i + 1 >= a.size()) throw std::runtime_error(std::string(what) + " needs a value");
            return a[++i];
        };
        if (a[i] == "-o" || a[i] == "--output") output = next("-o");
        else if (a[i] == "--compression") node.push_back("compression:=" + next("--compression"));
        else if (a[i] == "--profile") node.push_back("profile:=" + next("--profile"));
        else if (a[i] == "--chunk-size") node.push_back("chunk_size:=" + next("--chunk-size"));
        else if (a[i] == "--lockstep") node.push_back("lockstep:=true");
        else if (a[i] == "--no-ros") node.push_back("ros_mirror:=false");
        else if (a[i] == "--background") node.push_back("background:=true");
        else if (a[i] == "--attach") attach.push_back(next("--attach"));
        else if (a[i] == "--launch") node.push_back("launch_file:=" + next("--launch"));
        else if (a[i] == "--prefix") {
            node.push_back("--prefix");
            node.push_back(next("--prefix"));
        } else if (a[i].starts_with("-")) throw std::runtime_error("unknown option " + a[i]);
        else topics.push_back(a[i]);
    }
    if (output.empty()) return usage_error("record needs -o FILE.mcap");
    if (topics.empty()) return usage_error("record needs at least one topic");
    node.push_back("output:=" + output);
    node.push_back("topics:=" + yaml_list(topics));
    if (!attach.empty()) node.push_back("attach:=" + yaml_list(attach));
    return exec_node("holo_bag_recorder", node);
}

int play(std::vector<std::string> a) {
    std::vector<std::string> node = {"--name", "bag_player"}, remaps, topics;
    std::string input;
    for (size_t i = 0; i < a.size(); ++i) {
        auto next = [&](const char* what) -> std::string {
            if (i + 1 >= a.size()) throw std::runtime_error(std::string(what) + " needs a value");
            return a[++i];
        };
        if (a[i] == "--rate") node.push_back("rate:=" + next("--rate"));
        else if (a[i] == "--loop") node.push_back("loop:=true");
        else if (a[i] == "--start") node.push_back("start_s:=" + next("--start"));
        else if (a[i] == "--lockstep") node.push_back("lockstep:=true");
        else if (a[i] == "--remap") remaps.push_back(next("--remap"));
        else if (a[i] == "--wait-for-readers") node.push_back("wait_for_readers:=" + next("--wait-for-readers"));
        else if (a[i] == "--topics") {
            while (i + 1 < a.size() && !a[i + 1].starts_with("-")) topics.push_back(a[++i]);
        } else if (a[i] == "--prefix") {
            node.push_back("--prefix");
            node.push_back(next("--prefix"));
        } else if (a[i].starts_with("-")) throw std::runtime_error("unknown option " + a[i]);
        else if (input.empty()) input = a[i];
        else throw std::runtime_error("unexpected argument " + a[i]);
    }
    if (input.empty()) return usage_error("play needs FILE.mcap");
    node.push_back("input:=" + input);
    if (!remaps.empty()) node.push_back("remap:=" + yaml_list(remaps));
    if (!topics.empty()) node.push_back("topics:=" + yaml_list(topics));
    return exec_node("holo_bag_player", node);
}

int info(std::vector<std::string> a) {
    std::string path;
    bool verify = false;
    for (const auto& s : a) {
        if (s == "--verify") verify = true;
        else if (s.starts_with("-")) return usage_error("unknown option " + s);
        else path = s;
    }
    if (path.empty()) return usage_error("info needs FILE.mcap");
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

int recover_cmd(std::vector<std::string> a) {
    std::string in, out;
    std::optional<mcap::Compression> comp;
    for (size_t i = 0; i < a.size(); ++i) {
        if (a[i] == "-o" && i + 1 < a.size()) out = a[++i];
        else if (a[i] == "--compression" && i + 1 < a.size()) {
            auto c = mcap::parse_compression(a[++i]);
            if (!c) return usage_error(c.error().message);
            comp = c.value();
        } else if (a[i].starts_with("-")) return usage_error("unknown option " + a[i]);
        else in = a[i];
    }
    if (in.empty() || out.empty()) return usage_error("recover needs BROKEN.mcap -o FIXED.mcap");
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

int export_cmd(std::vector<std::string> a) {
    std::vector<std::string> files;
    ExportOptions o;
    for (size_t i = 0; i < a.size(); ++i) {
        auto next = [&](const char* what) -> std::string {
            if (i + 1 >= a.size()) throw std::runtime_error(std::string(what) + " needs a value");
            return a[++i];
        };
        if (a[i] == "--compression") {
            auto c = mcap::parse_compression(next("--compression"));
            if (!c) return usage_error(c.error().message);
            o.compression = c.value();
        } else if (a[i] == "--wall-offset-ns") {
            const std::string v = next("--wall-offset-ns");
            char* end = nullptr;
            errno = 0;
            const long long n = std::strtoll(v.c_str(), &end, 10);
            if (v.empty() || *end || errno) return usage_error("--wall-offset-ns: not an integer: '" + v + "'");
            o.wall_offset_ns = n;
        } else if (a[i].starts_with("-")) return usage_error("unknown option " + a[i]);
        else files.push_back(a[i]);
    }
    if (files.size() != 2) return usage_error("export needs IN.mcap OUT.mcap");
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
    if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
        std::fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    std::string verb = argv[1];
    std::vector<std::string> args(argv + 2, argv + argc);
    for (const auto& a : args)
        if (a == "--help" || a == "-h") {  // `holo bag record --help`: the usage, exit 0
            std::fputs(kUsage, stdout);
            return 0;
        }
    try {
        if (verb == "record") return record(args);
        if (verb == "play") return play(args);
        if (verb == "info") return info(args);
        if (verb == "recover") return recover_cmd(args);
        if (verb == "export") return export_cmd(args);
    } catch (const std::exception& e) {
        return usage_error(e.what());
    }
    return usage_error("unknown command '" + verb + "' (record, play, info, recover, export)");
}
