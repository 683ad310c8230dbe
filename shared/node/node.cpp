#include "shared/node/node.hpp"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "msgs/render.hpp"
#include "shared/log/log.hpp"
#include "shared/node/status.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"

namespace holo {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns early and the loop sees the flag
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    signal(SIGPIPE, SIG_IGN);
    // The launcher starts nodes with both blocked (shared/launch/supervisor.cpp): one that arrived
    // during start-up is delivered to the handler now.
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGTERM);
    sigaddset(&stop, SIGINT);
    sigprocmask(SIG_UNBLOCK, &stop, nullptr);
}

double process_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

// Wall time since the kernel created this process (the launcher's fork, so the exec and the
// dynamic loader included), from /proc/self/stat's starttime (clock ticks since boot, so 10 ms
// steps); negative when it cannot be read.
double ms_since_process_start() {
    std::ifstream f("/proc/self/stat");
    std::string line;
    if (!std::getline(f, line)) return -1;
    const size_t paren = line.rfind(')');
    if (paren == std::string::npos) return -1;
    std::istringstream rest(line.substr(paren + 2));
    std::string field;
    // Fields 3.. follow the name; starttime is field 22.
    for (int i = 3; i < 22 && rest >> field; ++i) {}
    unsigned long long ticks = 0;
    if (!(rest >> ticks)) return -1;
    timespec now{};
    clock_gettime(CLOCK_BOOTTIME, &now);
    const double hz = double(sysconf(_SC_CLK_TCK));
    return (double(now.tv_sec) + double(now.tv_nsec) * 1e-9 - double(ticks) / hz) * 1e3;
}

void copy_name(char* dst, size_t n, std::string_view s) {
    std::memset(dst, 0, n);
    std::memcpy(dst, s.data(), std::min(s.size(), n - 1));
}

constexpr const char* kUsage =
    "usage: %s [--name NAME] [--prefix SHM_PREFIX] [--params-file FILE] [--params-name SHOWN]\n"
    "          [--origin FILE:LINE] [--param key:=value]... [key:=value]...\n"
    "          [--remap port:=topic]... [--status SHM_NAME] [--log-level debug|info|warn|error]\n"
    "          [--lockstep] [--timing-topic TOPIC]\n"
    "       %s --describe   (one line per port: port NAME in|out TYPE VERSION HASH SIZE MODE)\n";

}  // namespace

namespace node_detail {

class SampleImpl {
public:
    explicit SampleImpl(ring::Sample s) : sample(std::move(s)) {}
    ring::Sample sample;
};

class PortImpl {
public:
    PortDecl decl;
    std::string topic;
    std::optional<ring::Writer> writer;
    std::optional<ring::Reader> reader;
    node_status::PortCounters* counters = nullptr;
    node_status::Status* status = nullptr;  ///< the node's, for heartbeats inside waits
    uint64_t count = 0;
    uint64_t rejected = 0;
    uint64_t drops = 0;
    log::Throttle reject_throttle;
    uint64_t* activity = nullptr;  ///< Runtime's per-spin activity counter
};

}  // namespace node_detail

using node_detail::PortImpl;
using node_detail::SampleImpl;

struct node_detail::Runtime::State {
    std::string exe;
    std::string name;
    std::string prefix;
    double cpu_ms_at_init = 0;  ///< CPU the process used before main (loading its libraries)
    std::string status_name;
    std::string timing_topic;
    bool lockstep = false;
    Params params;
    std::vector<PortDecl> ports;
    std::map<std::string, std::string> remaps;
    std::vector<std::unique_ptr<PortImpl>> port_impls;
    shm::Mapping status_map;
    node_status::Status* status = nullptr;
    std::optional<ring::Writer> timing_writer;

    std::vector<std::string> step_names;
    std::vector<double> frame_ms;  ///< this frame's accumulated ms per step
    std::vector<double> mean_ms;
    bool frame_has_steps = false;
    uint64_t activity = 0;
    uint64_t activity_at_begin = 0;
    uint64_t frames = 0;
    uint64_t dropped = 0;
    uint64_t exceptions = 0;
    double total_mean_ms = 0;
    log::Throttle exception_throttle;
    bool start_failed = false;
    std::string fail_reason;
    /// Other nodes' status segments, mapped read-only by note_of(), and when to try again to
    /// open one that was not there.
    std::map<std::string, shm::Mapping> peer_status;
    std::map<std::string, int64_t> peer_retry_ns;
};

namespace {
/// The status heartbeat (no-op without a status segment).
void beat(node_detail::Runtime::State& s) {
    if (s.status) s.status->heartbeat_ns.store(shm::now_ns(), std::memory_order_relaxed);
}
}  // namespace

// ---- PublisherBase / SubscriberBase ----

std::span<std::byte> PublisherBase::acquire() {
    // A lockstep writer waits (up to WriterOptions::lockstep_timeout) for its readers and cannot
    // beat meanwhile: tell the watchdog how long the wait may take.
    auto* st = p_->status;
    const bool may_wait = st && p_->writer->lockstep_readers() > 0;
    if (may_wait)
        st->busy_until_ns.store(shm::now_ns() + ring::WriterOptions{}.lockstep_timeout.count() + 1'000'000'000LL,
                                std::memory_order_relaxed);
    std::span<std::byte> s = p_->writer->acquire();
    if (may_wait) {
        st->heartbeat_ns.store(shm::now_ns(), std::memory_order_relaxed);
        st->busy_until_ns.store(0, std::memory_order_relaxed);
    }
    if (s.empty()) {
        ++p_->drops;
        if (p_->counters) p_->counters->missed.store(p_->drops, std::memory_order_relaxed);
    }
    return s;
}

void PublisherBase::commit(size_t bytes) {
    p_->writer->commit(bytes);
    ++p_->count;
    ++*p_->activity;
    if (p_->counters) p_->counters->count.store(p_->count, std::memory_order_relaxed);
}

bool PublisherBase::publish(const void* data, size_t bytes) {
    if (bytes > p_->writer->slot_size() || !p_->writer->publish(data, bytes)) {
        ++p_->drops;
        if (p_->counters) p_->counters->missed.store(p_->drops, std::memory_order_relaxed);
        return false;
    }
    ++p_->count;
    ++*p_->activity;
    if (p_->counters) p_->counters->count.store(p_->count, std::memory_order_relaxed);
    return true;
}

size_t PublisherBase::slot_size() const { return p_->writer->slot_size(); }
uint64_t PublisherBase::published() const { return p_->count; }
const std::string& PublisherBase::topic() const { return p_->topic; }

namespace {
std::optional<SubscriberBase::Raw> wrap(PortImpl* p, std::optional<ring::Sample> s) {
    if (!s) return std::nullopt;
    if (s->size() < p->decl.fixed_size) {
        ++p->rejected;
        if (p->counters) p->counters->rejected.store(p->rejected, std::memory_order_relaxed);
        log::warn_throttled(p->reject_throttle, "{}: dropped a {}-byte frame, shorter than {} ({} bytes)",
                            p->topic, s->size(), p->decl.type_name, p->decl.fixed_size);
        return std::nullopt;
    }
    ++p->count;
    ++*p->activity;
    if (p->counters) {
        p->counters->count.store(p->count, std::memory_order_relaxed);
        p->counters->missed.store(p->reader->missed(), std::memory_order_relaxed);
    }
    const uint64_t seq = s->seq();
    const size_t size = s->size();
    const std::byte* data = s->data().data();
    auto pin = std::make_shared<SampleImpl>(std::move(*s));
    return SubscriberBase::Raw{std::move(pin), data, size, seq};
}
}  // namespace

std::optional<SubscriberBase::Raw> SubscriberBase::wait(std::chrono::nanoseconds timeout) {
    // In slices of at most kSlice, beating between them: a node waiting for its input is alive.
    constexpr std::chrono::nanoseconds kSlice = std::chrono::milliseconds(500);
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!g_stop.load(std::memory_order_relaxed)) {
        const auto left = end - std::chrono::steady_clock::now();
        auto s = p_->reader->wait(std::clamp<std::chrono::nanoseconds>(left, std::chrono::nanoseconds(0), kSlice));
        if (s) return wrap(p_, std::move(s));
        if (p_->status) p_->status->heartbeat_ns.store(shm::now_ns(), std::memory_order_relaxed);
        if (left <= kSlice) return std::nullopt;
    }
    return std::nullopt;
}
std::optional<SubscriberBase::Raw> SubscriberBase::latest() { return wrap(p_, p_->reader->latest()); }
uint64_t SubscriberBase::received() const { return p_->count; }
uint64_t SubscriberBase::missed() const { return p_->reader->missed(); }
uint64_t SubscriberBase::rejected() const { return p_->rejected; }
const std::string& SubscriberBase::topic() const { return p_->topic; }

// ---- ScopedStep / NodeContext ----

ScopedStep::ScopedStep(NodeContext* ctx, int index) : ctx_(ctx), index_(index), start_ns_(shm::now_ns()) {}
ScopedStep::~ScopedStep() { stop(); }
void ScopedStep::stop() {
    if (!ctx_) return;
    ctx_->end_step(index_, start_ns_);
    ctx_ = nullptr;
}

const std::string& NodeContext::name() const { return rt_->state().name; }
const std::string& NodeContext::shm_prefix() const { return rt_->state().prefix; }
bool NodeContext::stop_requested() const {
    beat(rt_->state());  // a node that asks is making progress (long work polls this)
    return g_stop.load(std::memory_order_relaxed);
}
const std::atomic<bool>* NodeContext::stop_flag() const { return &g_stop; }
bool NodeContext::lockstep() const { return rt_->state().lockstep; }

std::string NodeContext::topic_of(std::string_view port) const {
    for (const auto& p : rt_->state().port_impls)
        if (p->decl.name == port) return p->topic;
    return {};
}

PortImpl* NodeContext::port_impl(std::string_view port, PortDirection dir, uint64_t hash) {
    for (auto& p : rt_->state().port_impls) {
        if (p->decl.name != port) continue;
        HOLO_CHECK(p->decl.direction == dir, "port '%s' of node %s is declared as an %s", p->decl.name.c_str(),
                   rt_->state().name.c_str(), p->decl.direction == PortDirection::kIn ? "input" : "output");
        HOLO_CHECK(p->decl.type_hash == hash, "port '%s' of node %s is declared with type %s",
                   p->decl.name.c_str(), rt_->state().name.c_str(), p->decl.type_name.c_str());
        return p.get();
    }
    HOLO_CHECK(false, "node %s: port '%.*s' is not in ports()", rt_->state().name.c_str(),
               static_cast<int>(port.size()), port.data());
    return nullptr;
}

namespace {
int step_index(node_detail::Runtime::State& s, std::string_view name) {
    for (size_t i = 0; i < s.step_names.size(); ++i)
        if (s.step_names[i] == name) return static_cast<int>(i);
    if (s.step_names.size() >= static_cast<size_t>(node_status::kMaxSteps)) return -1;
    s.step_names.emplace_back(name);
    s.frame_ms.push_back(0);
    s.mean_ms.push_back(0);
    const int i = static_cast<int>(s.step_names.size() - 1);
    if (s.status) {
        copy_name(s.status->step_name[i], sizeof(s.status->step_name[i]), name);
        s.status->step_count.store(static_cast<uint32_t>(i + 1), std::memory_order_release);
    }
    return i;
}
}  // namespace

ScopedStep NodeContext::step(std::string_view name) {
    return ScopedStep(this, step_index(rt_->state(), name));
}

void NodeContext::record_step(std::string_view name, double ms) {
    auto& s = rt_->state();
    const int i = step_index(s, name);
    if (i < 0) return;
    s.frame_ms[i] += ms;
    s.frame_has_steps = true;
}

void NodeContext::end_step(int index, int64_t start_ns) {
    if (index < 0) return;
    auto& s = rt_->state();
    s.frame_ms[index] += static_cast<double>(shm::now_ns() - start_ns) * 1e-6;
    s.frame_has_steps = true;
}

void NodeContext::heartbeat() { beat(rt_->state()); }

void NodeContext::fail_start(std::string reason) {
    auto& s = rt_->state();
    if (s.start_failed) return;
    s.start_failed = true;
    s.fail_reason = reason.empty() ? "start-up failed (no reason given)" : std::move(reason);
}

bool NodeContext::start_failed() const { return rt_->state().start_failed; }

void NodeContext::drop_frame(log::Throttle& throttle, uint64_t seq, std::string_view why) {
    count_dropped();
    log::warn_throttled(throttle, "dropped frame seq {}: {}", seq, why);
}

void NodeContext::count_dropped(uint64_t n) {
    auto& s = rt_->state();
    s.dropped += n;
    if (s.status) s.status->dropped.store(s.dropped, std::memory_order_relaxed);
}

void NodeContext::set_note(std::string_view note) {
    auto& s = rt_->state();
    if (!s.status) return;
    const uint32_t seq = s.status->note_seq.load(std::memory_order_relaxed);
    s.status->note_seq.store(seq + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    char text[node_status::kNoteBytes];
    copy_name(text, sizeof(text), note);
    for (size_t i = 0; i < sizeof(text); ++i)
        std::atomic_ref<char>(s.status->note[i]).store(text[i], std::memory_order_relaxed);
    s.status->note_seq.store(seq + 2, std::memory_order_release);
}

std::string NodeContext::note_of(std::string_view node) {
    auto& s = rt_->state();
    const std::string key(node);
    auto it = s.peer_status.find(key);
    if (it == s.peer_status.end()) {
        const int64_t now = shm::now_ns();
        int64_t& retry = s.peer_retry_ns[key];
        if (now < retry) return {};
        retry = now + 1'000'000'000;  // no launch, or not started yet: look again in a second
        auto m = shm::Mapping::open(node_status::segment_name(s.prefix, node), false);
        if (!m || m->size() < sizeof(node_status::Status)) return {};
        const auto* st = reinterpret_cast<const node_status::Status*>(m->data());
        if (st->magic != node_status::kStatusMagic || st->version != node_status::kStatusVersion) return {};
        it = s.peer_status.emplace(key, std::move(m).value()).first;
    }
    return node_status::read_note(*reinterpret_cast<const node_status::Status*>(it->second.data()));
}

// ---- Runtime ----

namespace node_detail {

Runtime::Runtime() : s_(std::make_unique<State>()), ctx_(this) {}
Runtime::~Runtime() = default;
Params& Runtime::params() { return s_->params; }
NodeContext& Runtime::context() { return ctx_; }
bool Runtime::stop_requested() const { return g_stop.load(std::memory_order_relaxed); }

std::optional<int> Runtime::init(int argc, char** argv, std::vector<PortDecl> ports) {
    // First: a launcher that stops a node right after starting it (e.g. on_exit: shutdown of
    // another) gets a clean exit 0, not death by the default SIGTERM action (the launcher keeps
    // SIGTERM blocked until here).
    install_signal_handlers();
    State& s = *s_;
    s.cpu_ms_at_init = process_cpu_ms();
    s.ports = std::move(ports);
    s.exe = argc > 0 ? argv[0] : "holo_node";
    std::string base = s.exe.substr(s.exe.find_last_of('/') + 1);
    s.name = base.rfind("holo_", 0) == 0 ? base.substr(5) : base;
    const char* env_prefix = std::getenv("HOLO_SHM_PREFIX");
    s.prefix = env_prefix && *env_prefix ? env_prefix : "holo";
    std::string params_file, params_name, log_level = "info";
    Location origin{"command line"};
    std::vector<std::pair<Location, std::string>> inline_params;
    std::vector<std::string> overrides;
    bool describe = false;

    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&](std::string& out) {
            if (i + 1 >= argc) return false;
            out = argv[++i];
            return true;
        };
        std::string v;
        bool okv = true;
        if (a == "--describe") describe = true;
        else if (a == "--help" || a == "-h") {
            std::printf(kUsage, base.c_str(), base.c_str());
            return 0;
        } else if (a == "--lockstep") s.lockstep = true;
        else if (a == "--name") okv = value(s.name);
        else if (a == "--prefix") okv = value(s.prefix);
        else if (a == "--params-file") okv = value(params_file);
        else if (a == "--params-name") okv = value(params_name);
        else if (a == "--status") okv = value(s.status_name);
        else if (a == "--timing-topic") okv = value(s.timing_topic);
        else if (a == "--log-level") okv = value(log_level);
        else if (a == "--origin") {
            okv = value(v);
            if (okv) {
                const size_t c = v.rfind(':');
                origin = Location{v, 0, 0};
                if (c != std::string::npos && c + 1 < v.size() &&
                    v.find_first_not_of("0123456789", c + 1) == std::string::npos) {
                    origin.file = v.substr(0, c);
                    origin.line = std::atoi(v.c_str() + c + 1);
                }
            }
        } else if (a == "--param") {
            okv = value(v);
            if (okv) inline_params.emplace_back(origin, v);
        } else if (a == "--remap") {
            okv = value(v);
            const size_t at = v.find(":=");
            if (okv && (at == std::string::npos || at == 0 || at + 2 == v.size())) {
                std::fprintf(stderr, "%s: --remap expects port:=topic, found '%s'\n", base.c_str(), v.c_str());
                return kExitConfig;
            }
            if (okv) s.remaps[v.substr(0, at)] = v.substr(at + 2);
        } else if (a.find(":=") != std::string::npos && a[0] != '-') {
            overrides.push_back(a);
        } else {
            std::fprintf(stderr, "%s: unknown argument '%s'\n", base.c_str(), a.c_str());
            std::fprintf(stderr, kUsage, base.c_str(), base.c_str());
            return kExitConfig;
        }
        if (!okv) {
            std::fprintf(stderr, "%s: %s needs a value\n", base.c_str(), a.c_str());
            return kExitConfig;
        }
    }

    if (describe) {
        for (const auto& p : s.ports)
            std::printf("port %s %s %s %u %016llx %zu %s\n", p.name.c_str(),
                        p.direction == PortDirection::kIn ? "in" : "out", p.type_name.c_str(), p.version,
                        static_cast<unsigned long long>(p.type_hash), p.fixed_size,
                        p.mode == ReadMode::kLockstep ? "lockstep" : "live");
        return 0;
    }

    log::Level level = log::Level::kInfo;
    if (log_level == "debug") level = log::Level::kDebug;
    else if (log_level == "warn") level = log::Level::kWarn;
    else if (log_level == "error") level = log::Level::kError;
    else if (log_level != "info") {
        std::fprintf(stderr, "%s: --log-level expects debug|info|warn|error, found '%s'\n", base.c_str(),
                     log_level.c_str());
        return kExitConfig;
    }
    log::init(s.name, level);
    // stdout is the launcher's pipe: line-buffer it so a node's printf lines arrive as they happen.
    std::setvbuf(stdout, nullptr, _IOLBF, 0);

    std::string errors;
    auto add = [&](const std::string& e) { errors += (errors.empty() ? "" : "\n") + e; };
    if (!params_file.empty()) {
        auto p = Params::from_file(params_file, params_name.empty() ? params_file : params_name);
        if (!p) add(p.error().message);
        else s.params = std::move(p).value();
    }
    for (const auto& [loc, text] : inline_params)
        if (auto r = s.params.set(text, loc); !r) add(r.error().message);
    for (const auto& text : overrides)
        if (auto r = s.params.set(text, Location{"command line"}); !r) add(r.error().message);
    for (const auto& [port, topic] : s.remaps) {
        bool found = false;
        for (const auto& p : s.ports) found = found || p.name == port;
        if (!found) {
            std::string names;
            for (const auto& p : s.ports) names += (names.empty() ? "" : ", ") + p.name;
            add(fmt::format("--remap {}:={}: node {} has no port '{}' (ports: {})", port, topic, s.name, port, names));
        }
    }
    if (!errors.empty()) return config_failed(Error{errors});
    return std::nullopt;
}

int Runtime::config_failed(const Error& e) {
    size_t start = 0;
    const std::string& m = e.message;
    while (start <= m.size()) {
        size_t nl = m.find('\n', start);
        if (nl == std::string::npos) nl = m.size();
        if (nl > start) log::error("config: {}", m.substr(start, nl - start));
        start = nl + 1;
    }
    return kExitConfig;
}

std::optional<int> Runtime::open() {
    State& s = *s_;
    if (!s.status_name.empty()) {
        auto m = shm::Mapping::open(s.status_name);
        if (!m || m->size() < sizeof(node_status::Status)) {
            log::error("cannot open status segment {}: {}", s.status_name,
                       m ? "too small" : m.error().message);
            return kExitResource;
        }
        s.status_map = std::move(m).value();
        s.status = reinterpret_cast<node_status::Status*>(s.status_map.data());
        if (s.status->magic != node_status::kStatusMagic || s.status->version != node_status::kStatusVersion) {
            log::error("status segment {} has magic {:x} version {}, expected {:x} version {}", s.status_name,
                       s.status->magic, s.status->version, node_status::kStatusMagic, node_status::kStatusVersion);
            return kExitResource;
        }
        s.status->pid.store(static_cast<int32_t>(getpid()));
        s.status->state.store(static_cast<uint32_t>(node_status::State::kStarting));
        s.status->heartbeat_ns.store(shm::now_ns());
    }
    ring::WriterOptions wopt;
    wopt.stop_flag = &g_stop;
    // A respawned source counts its capture seq from 0 again; the ring shifts it past the newest
    // seq on the segment, so seq pairing downstream (merge_sync: seq) never sees a seq twice.
    // Every message starts with its msgs::Header, whose first field is that seq.
    wopt.continue_seq = true;
    for (size_t i = 0; i < s.ports.size(); ++i) {
        auto impl = std::make_unique<PortImpl>();
        impl->decl = s.ports[i];
        impl->status = s.status;
        impl->activity = &s.activity;
        auto it = s.remaps.find(impl->decl.name);
        impl->topic = it != s.remaps.end() ? it->second : s.name + "/" + impl->decl.name;
        const ring::TypeId type{impl->decl.type_name, impl->decl.version, impl->decl.type_hash};
        if (impl->decl.direction == PortDirection::kOut) {
            auto w = ring::Writer::open(s.prefix, impl->topic, type, wopt);
            if (!w) {
                log::error("output port '{}': {}", impl->decl.name, w.error().message);
                return kExitResource;
            }
            if (w->slot_size() < impl->decl.fixed_size) {
                log::error("output port '{}': topic {} has {}-byte slots, smaller than {} ({} bytes)",
                           impl->decl.name, impl->topic, w->slot_size(), impl->decl.type_name,
                           impl->decl.fixed_size);
                return kExitResource;
            }
            impl->writer = std::move(w).value();
        } else {
            const bool lockstep = s.lockstep || impl->decl.mode == ReadMode::kLockstep;
            auto r = ring::Reader::open(s.prefix, impl->topic, type, lockstep ? ring::Mode::kLockstep : ring::Mode::kLive);
            if (!r) {
                log::error("input port '{}': {}", impl->decl.name, r.error().message);
                return kExitResource;
            }
            impl->reader = std::move(r).value();
        }
        if (s.status && i < static_cast<size_t>(node_status::kMaxPorts)) {
            auto& c = s.status->ports[i];
            copy_name(c.name, sizeof(c.name), impl->decl.name);
            copy_name(c.topic, sizeof(c.topic), impl->topic);
            c.direction = impl->decl.direction == PortDirection::kOut ? 1 : 0;
            impl->counters = &c;
            s.status->port_count.store(static_cast<uint32_t>(i + 1), std::memory_order_release);
        }
        s.port_impls.push_back(std::move(impl));
    }
    if (!s.timing_topic.empty()) {
        auto w = ring::Writer::open(s.prefix, s.timing_topic, ring::type_id<msgs::NodeTiming>(), wopt);
        if (!w) {
            log::error("--timing-topic: {}", w.error().message);
            return kExitResource;
        }
        s.timing_writer = std::move(w).value();
    }
    return std::nullopt;
}

void Runtime::set_ready() {
    // Status first, then the log line: the launcher may wake on the line and read the status at
    // once (with it the other way round, a restart's readiness waited for the next status poll).
    if (s_->status) {
        // A beat too: the constructor may have run longer than the node's watchdog_s.
        s_->status->heartbeat_ns.store(shm::now_ns());
        s_->status->ready_ns.store(shm::now_ns());
        s_->status->state.store(static_cast<uint32_t>(node_status::State::kReady));
    }
    // What the start-up cost, for the respawn budget (docs/reliability.md): the CPU before main is
    // the dynamic loader's (relocating the node's shared libraries), the rest the node's own.
    const double cpu = process_cpu_ms();
    log::info("ready (prefix {}, {} ports; start-up {:.0f} ms CPU, {:.0f} of it before main, {:.0f} ms since fork)",
              s_->prefix, s_->port_impls.size(), cpu, s_->cpu_ms_at_init, ms_since_process_start());
}

void Runtime::begin_spin() {
    State& s = *s_;
    s.activity_at_begin = s.activity;
    s.frame_has_steps = false;
    std::fill(s.frame_ms.begin(), s.frame_ms.end(), 0.0);
}

void Runtime::end_spin() {
    State& s = *s_;
    const int64_t now = shm::now_ns();
    if (s.status) s.status->heartbeat_ns.store(now, std::memory_order_relaxed);
    if (!s.frame_has_steps && s.activity == s.activity_at_begin) return;
    ++s.frames;
    double total = 0;
    constexpr double kAlpha = 0.1;
    for (size_t i = 0; i < s.frame_ms.size(); ++i) {
        total += s.frame_ms[i];
        s.mean_ms[i] = s.frames == 1 ? s.frame_ms[i] : (1 - kAlpha) * s.mean_ms[i] + kAlpha * s.frame_ms[i];
    }
    s.total_mean_ms = s.frames == 1 ? total : (1 - kAlpha) * s.total_mean_ms + kAlpha * total;
    if (s.status) {
        for (size_t i = 0; i < s.frame_ms.size(); ++i) {
            s.status->step_last_ms[i].store(s.frame_ms[i], std::memory_order_relaxed);
            s.status->step_mean_ms[i].store(s.mean_ms[i], std::memory_order_relaxed);
        }
        s.status->total_last_ms.store(total, std::memory_order_relaxed);
        s.status->total_mean_ms.store(s.total_mean_ms, std::memory_order_relaxed);
        s.status->frames.store(s.frames, std::memory_order_relaxed);
    }
    if (s.timing_writer && s.frame_has_steps) {
        msgs::NodeTiming t{};
        t.header.seq = s.frames;
        t.header.stamp_ns = now;
        msgs::set_frame_id(t.header, s.name);
        copy_name(t.node, sizeof(t.node), s.name);
        t.step_count = static_cast<uint32_t>(std::min<size_t>(s.frame_ms.size(), msgs::NodeTiming::kMaxSteps));
        for (uint32_t i = 0; i < t.step_count; ++i) {
            copy_name(t.step_name[i], sizeof(t.step_name[i]), s.step_names[i]);
            t.step_ms[i] = s.frame_ms[i];
        }
        t.total_ms = total;
        s.timing_writer->publish(&t, sizeof(t));
    }
}

void Runtime::spin_failed(const char* what) {
    State& s = *s_;
    ++s.exceptions;
    if (s.status) s.status->exceptions.store(s.exceptions, std::memory_order_relaxed);
    log::warn_throttled(s.exception_throttle, "frame dropped: exception escaped spin_once(): {}", what);
}

int Runtime::start_failed_exit() {
    State& s = *s_;
    log::error("start-up failed: {}", s.fail_reason);
    if (s.status) {
        copy_name(s.status->fail_reason, sizeof(s.status->fail_reason), s.fail_reason);
        s.status->state.store(static_cast<uint32_t>(node_status::State::kFailed), std::memory_order_release);
    }
    return kExitStartFailed;
}

void Runtime::set_stopping() {
    log::info("stopping after {} frames", s_->frames);
    if (s_->status) s_->status->state.store(static_cast<uint32_t>(node_status::State::kStopping));
}

}  // namespace node_detail

namespace node_status {

std::string read_note(const Status& st) {
    for (int attempt = 0; attempt < 3; ++attempt) {
        const uint32_t before = st.note_seq.load(std::memory_order_acquire);
        if (before & 1u) continue;
        char text[kNoteBytes];
        for (size_t i = 0; i < sizeof(text); ++i)
            text[i] = std::atomic_ref<char>(const_cast<char&>(st.note[i])).load(std::memory_order_relaxed);
        std::atomic_thread_fence(std::memory_order_acquire);
        if (st.note_seq.load(std::memory_order_relaxed) == before) return std::string(text, strnlen(text, sizeof(text)));
    }
    return {};
}

void clear_for_start(Status& st) {
    // Odd while the text is cleared, then the next even value: a reader that was copying the
    // previous process's note sees the count move and reads again (a restart at 0 could bring the
    // count back to the value it saw before and let a torn text through).
    const uint32_t writing = st.note_seq.load(std::memory_order_relaxed) | 1u;
    st.note_seq.store(writing, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    static_assert(offsetof(Status, note_seq) + sizeof(Status::note_seq) == offsetof(Status, note) &&
                      sizeof(Status) - offsetof(Status, note) - sizeof(Status::note) < alignof(Status),
                  "note_seq and then the note are the last fields: everything before is cleared at once");
    std::memset(static_cast<void*>(&st), 0, offsetof(Status, note_seq));
    for (char& c : st.note) std::atomic_ref<char>(c).store(0, std::memory_order_relaxed);
    st.note_seq.store(writing + 1, std::memory_order_release);
}

std::string segment_name(std::string_view prefix, std::string_view node) {
    return fmt::format("/holo-node.{}.{}", prefix, node);
}

size_t segment_bytes() {
    const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
    return (sizeof(Status) + page - 1) / page * page;
}

}  // namespace node_status

}  // namespace holo
