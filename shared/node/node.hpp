#pragma once
// The node base: what every node executable shares. A node is a class
//
//   class MyNode {
//   public:
//       struct Config {
//           double gain = 1.0;                                      // defaults here
//           static holo::Result<Config> parse(holo::Params& p);     // ranges, unknown keys
//       };
//       static std::vector<holo::PortDecl> ports() {
//           return {holo::input<msgs::Blob>("in"), holo::output<msgs::Blob>("out")};
//       }
//       MyNode(holo::NodeContext& ctx, const Config& cfg)           // cannot fail
//           : ctx_(ctx), in_(ctx.subscriber<msgs::Blob>("in")), out_(ctx.publisher<msgs::Blob>("out")) {}
//       void spin_once() {                                          // called until SIGTERM
//           auto s = in_.wait(std::chrono::milliseconds(100));      // block with a timeout
//           if (!s) return;
//           if (s->size() < s->msg().payload_offset) { ctx_.count_dropped(); return; }  // bad frame
//           auto t = ctx_.step("copy");                             // timed until t dies
//           msgs::Blob* m = out_.loan();                            // zero-copy slot, or nullptr
//           if (!m) return;                                         // no free slot: dropped, counted
//           ... fill *m and the bytes after it (out_.loaned_bytes()) ...
//           out_.commit(total_bytes);
//       }
//   };
//   int main(int argc, char** argv) { return holo::run_node<MyNode>(argc, argv); }
//
// run_node first installs its SIGTERM/SIGINT handlers and unblocks both (the launcher starts
// nodes with them blocked, so a stop that arrives during start-up is a clean stop; an executable
// the launcher runs must therefore use run_node). It then parses the command line, loads the params, calls Config::parse (then reports every key
// nothing read), opens every declared port's ring (resource failures end the process with a
// message before the node exists), constructs the node, reports ready, and calls spin_once() until
// SIGTERM/SIGINT. An exception escaping spin_once() is a bad frame: counted, logged with a
// throttle, and the loop goes on.
//
// Command line (the launcher builds it; usable by hand):
//   holo_NODE [--name NAME] [--prefix SHM_PREFIX] [--params-file FILE] [--params-name SHOWN]
//             [--origin FILE:LINE] [--param key:=value]... [key:=value]...
//             [--remap port:=topic]... [--status SHM_NAME] [--log-level debug|info|warn|error]
//             [--lockstep] [--timing-topic TOPIC]
//   holo_NODE --describe      one line per port: "port NAME in|out TYPE VERSION HASH SIZE live|lockstep"
//   holo_NODE --help
// --name defaults to the executable name without "holo_"; --prefix defaults to $HOLO_SHM_PREFIX or
// "holo". A port's topic defaults to "NAME/port" unless remapped. Every --param after an
// --origin carries that location in errors (the launcher passes the launch file's line); a bare
// key:=value is an override from the "command line". --lockstep reads every input in lockstep
// mode; --timing-topic publishes a msgs::NodeTiming per frame on TOPIC. Exit codes: 0 clean stop,
// kExitConfig for bad configuration (the launcher does not respawn it), kExitResource when a ring
// cannot be opened, kExitStartFailed after NodeContext::fail_start. More in shared/node/README.md.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "msgs/message.hpp"
#include "shared/core/check.hpp"
#include "shared/core/result.hpp"
#include "shared/params/params.hpp"

namespace holo {

namespace log {
class Throttle;
}  // namespace log

inline constexpr int kExitConfig = 78;    ///< sysexits EX_CONFIG: bad params or flags; not respawned
inline constexpr int kExitResource = 71;  ///< EX_OSERR: a ring or status segment failed to open
/// EX_TEMPFAIL: the node's constructor called NodeContext::fail_start (start-up failed; the
/// launcher respawns it under its policy, since a race such as a cache being written can heal).
inline constexpr int kExitStartFailed = 75;
/// EX_DATAERR: the node's input data is damaged (bag_player at a bad chunk); not respawned, since
/// a new process would meet the same damage.
inline constexpr int kExitDataError = 65;

enum class PortDirection { kIn, kOut };

/// How an input reads: kLive takes the newest frame and counts what it skipped; kLockstep
/// reads every frame and makes the writer wait for it (offline runs, tests).
enum class ReadMode { kLive, kLockstep };

/// One port of a node, as ports() declares it and --describe prints it.
struct PortDecl {
    std::string name;
    PortDirection direction = PortDirection::kIn;
    std::string type_name;   ///< M::kTypeName
    uint32_t version = 0;    ///< M::kVersion
    uint64_t type_hash = 0;  ///< msgs::type_hash<M>()
    size_t fixed_size = 0;   ///< sizeof(M): the smallest sample a reader accepts
    ReadMode mode = ReadMode::kLive;  ///< inputs only
};

template <msgs::Message M>
PortDecl input(std::string name, ReadMode mode = ReadMode::kLive) {
    return {std::move(name), PortDirection::kIn, std::string(M::kTypeName), M::kVersion,
            msgs::type_hash<M>(), sizeof(M), mode};
}
template <msgs::Message M>
PortDecl output(std::string name) {
    return {std::move(name), PortDirection::kOut, std::string(M::kTypeName), M::kVersion,
            msgs::type_hash<M>(), sizeof(M), ReadMode::kLive};
}

namespace node_detail {
class PortImpl;
class SampleImpl;
}  // namespace node_detail

/// A received message, pinned in its ring slot until this object dies (keep it short-lived).
/// Valid samples are at least sizeof(M) bytes; planes still need msgs::plane_fits(plane, size()).
template <msgs::Message M>
class Received {
public:
    const M& msg() const { return *reinterpret_cast<const M*>(data_); }
    const M* operator->() const { return &msg(); }
    /// The whole message: the fixed struct and the planes after it.
    std::span<const std::byte> bytes() const { return {data_, size_}; }
    const std::byte* data() const { return data_; }
    size_t size() const { return size_; }
    /// The ring's publish counter of this sample (increments by one per publish).
    uint64_t ring_seq() const { return ring_seq_; }

    Received(std::shared_ptr<node_detail::SampleImpl> pin, const std::byte* data, size_t size,
             uint64_t ring_seq)
        : pin_(std::move(pin)), data_(data), size_(size), ring_seq_(ring_seq) {}

private:
    std::shared_ptr<node_detail::SampleImpl> pin_;
    const std::byte* data_;
    size_t size_;
    uint64_t ring_seq_;
};

/// Untyped handles over the ring; Publisher<M>/Subscriber<M> add the type. Not for node code.
class PublisherBase {
public:
    std::span<std::byte> acquire();
    void commit(size_t bytes);
    bool publish(const void* data, size_t bytes);
    size_t slot_size() const;
    uint64_t published() const;
    const std::string& topic() const;
    explicit PublisherBase(node_detail::PortImpl* p) : p_(p) {}

protected:
    node_detail::PortImpl* p_;
};

class SubscriberBase {
public:
    struct Raw {
        std::shared_ptr<node_detail::SampleImpl> pin;
        const std::byte* data;
        size_t size;
        uint64_t ring_seq;
    };
    std::optional<Raw> wait(std::chrono::nanoseconds timeout);
    std::optional<Raw> latest();
    uint64_t received() const;
    uint64_t missed() const;
    uint64_t rejected() const;
    const std::string& topic() const;
    explicit SubscriberBase(node_detail::PortImpl* p) : p_(p) {}

protected:
    node_detail::PortImpl* p_;
};

/// The writing end of an output port. A cheap handle (copyable) onto a ring the context owns.
/// Thread-safety: one thread publishes on a port at a time.
template <msgs::Message M>
class Publisher : public PublisherBase {
public:
    using PublisherBase::PublisherBase;
    /// Zero-copy: a free slot (slot_size() bytes) with a zeroed M at its start; fill it (planes
    /// after the struct, see msgs::layout_planes) and commit(total bytes). Never blocks in live
    /// mode; nullptr when no slot is free (the frame is dropped and counted by the ring) or a stop
    /// was requested while a lockstep reader held the writer back. Calling it again before
    /// commit() returns the same slot. run_node checked slot_size() >= sizeof(M) at open.
    M* loan() {
        std::span<std::byte> s = acquire();
        if (s.size() < sizeof(M)) return nullptr;
        slot_ = s;
        return new (s.data()) M{};
    }
    /// The bytes of the current loan (the M at offset 0).
    std::span<std::byte> loaned_bytes() const { return slot_; }
    /// Copy path: publishes `bytes` bytes starting at `m` (default: just the fixed struct).
    /// False when they do not fit a slot (the frame is dropped and counted).
    bool publish(const M& m, size_t bytes = sizeof(M)) { return PublisherBase::publish(&m, bytes); }

private:
    std::span<std::byte> slot_;
};

/// The reading end of an input port. Samples smaller than sizeof(M) are dropped and counted
/// (rejected()). Thread-safety: one thread reads a port at a time.
template <msgs::Message M>
class Subscriber : public SubscriberBase {
public:
    using SubscriberBase::SubscriberBase;
    /// The next unread sample (live mode: the newest; skipped ones add to missed()), or nullopt
    /// after `timeout` or when a stop was requested.
    std::optional<Received<M>> wait(std::chrono::nanoseconds timeout) { return typed(SubscriberBase::wait(timeout)); }
    /// The newest sample without waiting, or nullopt when none is new.
    std::optional<Received<M>> latest() { return typed(SubscriberBase::latest()); }

private:
    static std::optional<Received<M>> typed(std::optional<Raw> r) {
        if (!r) return std::nullopt;
        return Received<M>(std::move(r->pin), r->data, r->size, r->ring_seq);
    }
};

/// Times one step of the current frame from construction to destruction (or stop()).
class ScopedStep {
public:
    ScopedStep(class NodeContext* ctx, int index);
    ~ScopedStep();
    ScopedStep(const ScopedStep&) = delete;
    ScopedStep& operator=(const ScopedStep&) = delete;
    ScopedStep(ScopedStep&& o) noexcept : ctx_(o.ctx_), index_(o.index_), start_ns_(o.start_ns_) { o.ctx_ = nullptr; }
    void stop();

private:
    class NodeContext* ctx_;
    int index_;
    int64_t start_ns_;
};

namespace node_detail {
class Runtime;
}

/// What a node sees of the runtime: its name, its ports, timings, the stop flag.
/// Thread-safety: stop_requested() from any thread; the rest from the node's thread.
class NodeContext {
public:
    const std::string& name() const;
    const std::string& shm_prefix() const;
    /// True once SIGTERM/SIGINT arrived; spin_once() should return soon after.
    bool stop_requested() const;
    /// The flag behind stop_requested(), set from the signal handler; for APIs that poll a flag
    /// while they block (ring::WriterOptions::stop_flag). Valid for the life of the process.
    const std::atomic<bool>* stop_flag() const;
    /// True when the node runs with --lockstep (the launch file's `lockstep: true`). Declared
    /// inputs then read in lockstep already; a node that opens rings itself (e.g. bag_player,
    /// bag_recorder, whose topics come from their params) uses this as its lockstep default.
    bool lockstep() const;

    /// The declared output port `port`. Aborts (HOLO_CHECK) if ports() did not declare it as an
    /// output of type M: that is a bug in the node, not a configuration error.
    template <msgs::Message M>
    Publisher<M> publisher(std::string_view port) {
        return Publisher<M>(port_impl(port, PortDirection::kOut, msgs::type_hash<M>()));
    }
    /// The declared input port `port`, read in the mode its PortDecl gives (all inputs are
    /// lockstep when the node runs with --lockstep, i.e. the launch file's `lockstep: true`).
    template <msgs::Message M>
    Subscriber<M> subscriber(std::string_view port) {
        return Subscriber<M>(port_impl(port, PortDirection::kIn, msgs::type_hash<M>()));
    }
    /// The topic a port is bound to.
    std::string topic_of(std::string_view port) const;

    /// Starts timing a step of the current frame: `auto t = ctx.step("filter");`. Steps keep the
    /// order of their first use (at most msgs::NodeTiming::kMaxSteps names). A frame ends when
    /// spin_once() returns after recording a step or publishing; the CLI shows the last and mean
    /// ms per step (`holo node list -v`).
    ScopedStep step(std::string_view name);
    /// Records a step measured elsewhere (e.g. on a worker thread), in milliseconds.
    void record_step(std::string_view name, double ms);
    /// Counts a dropped bad frame (shown by `holo node list`); log it with a Throttle yourself.
    void count_dropped(uint64_t n = 1);
    /// A bad frame, dropped: counts it and logs "dropped frame seq SEQ: WHY" through `throttle`.
    void drop_frame(log::Throttle& throttle, uint64_t seq, std::string_view why);
    /// A one-line status of the node's own (at most 127 bytes), shown in the DETAIL column of
    /// `holo node list` while the node runs, e.g. the tracer's quality level. Cheap: call it per frame.
    void set_note(std::string_view note);
    /// The note of node `node` of the same launch (what `holo node list` shows for it), for a
    /// display of other nodes' state (the compositor's overlay); "" when it set none or this node
    /// runs outside a launch.
    std::string note_of(std::string_view node);

    /// Declares that start-up failed (for a constructor, which cannot fail in form): `reason`
    /// (e.g. "cannot start rendering: ...") is logged, written into the status segment with state
    /// `failed` (the launcher shows `failed: <reason>`), and run_node exits with kExitStartFailed
    /// as soon as the constructor returns, without calling spin_once(). The first reason given
    /// wins. From spin_once() it ends the process the same way after that call returns.
    void fail_start(std::string reason);
    /// True once fail_start() was called.
    bool start_failed() const;

    /// Marks the node alive (the status heartbeat the launcher's watchdog reads). The runtime
    /// beats after every spin_once(), inside ring waits, and whenever stop_requested() is asked;
    /// call it yourself only inside long work that does neither (more than a second).
    void heartbeat();

    explicit NodeContext(node_detail::Runtime* rt) : rt_(rt) {}

private:
    friend class ScopedStep;
    node_detail::PortImpl* port_impl(std::string_view port, PortDirection dir, uint64_t hash);
    void end_step(int index, int64_t start_ns);
    node_detail::Runtime* rt_;
};

namespace node_detail {

/// The runtime behind run_node; not for node code.
class Runtime {
public:
    Runtime();
    ~Runtime();
    /// Parses argv. Returns an exit code when the process should end now (--describe, --help, a bad
    /// flag), nullopt to go on.
    std::optional<int> init(int argc, char** argv, std::vector<PortDecl> ports);
    Params& params();
    /// Opens every port's ring and the status segment; an exit code on failure (already logged).
    std::optional<int> open();
    /// Logs a config error (one line per error line) and returns kExitConfig.
    int config_failed(const Error& e);
    NodeContext& context();
    void set_ready();
    void begin_spin();
    void end_spin();
    /// Counts and logs (throttled) an exception that escaped spin_once().
    void spin_failed(const char* what);
    /// After fail_start(): writes state failed and the reason into the status segment and
    /// returns kExitStartFailed.
    int start_failed_exit();
    void set_stopping();
    bool stop_requested() const;
    struct State;
    State& state() { return *s_; }

private:
    std::unique_ptr<State> s_;
    NodeContext ctx_;
};

}  // namespace node_detail

/// Runs node class N as this process (see the top of this file). Returns the process exit code.
template <typename N>
int run_node(int argc, char** argv) {
    node_detail::Runtime rt;
    if (auto code = rt.init(argc, argv, N::ports())) return *code;
    Result<typename N::Config> cfg = N::Config::parse(rt.params());
    if (!cfg) return rt.config_failed(cfg.error());
    if (auto r = rt.params().finish(); !r) return rt.config_failed(r.error());
    if (auto code = rt.open()) return *code;
    N node(rt.context(), cfg.value());
    if (rt.context().start_failed()) return rt.start_failed_exit();
    rt.set_ready();
    while (!rt.stop_requested()) {
        rt.begin_spin();
        try {
            node.spin_once();
        } catch (const std::exception& e) {
            rt.spin_failed(e.what());
        } catch (...) {
            rt.spin_failed("unknown exception");
        }
        rt.end_spin();
        if (rt.context().start_failed()) return rt.start_failed_exit();
    }
    rt.set_stopping();
    return 0;
}

}  // namespace holo
