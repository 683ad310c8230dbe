// Segment life cycle: names, creation (with stale-segment reclaim), validation on attach, stats.

#include <algorithm>
#include <cstring>
#include <thread>

#include "shared/ring/layout.hpp"
#include "shared/ring/ring.hpp"

namespace holo::ring {
namespace detail {
namespace {

constexpr uint64_t kMaxSlotSize = uint64_t{1} << 30;

constexpr uint64_t round_up(uint64_t v, uint64_t a) { return (v + a - 1) / a * a; }

bool name_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
}

struct Geometry {
    uint64_t stride, meta_offset, data_offset, total;
};

Geometry geometry(uint64_t slot_size, uint32_t slot_count) {
    Geometry g{};
    // Large slots start on page boundaries (page-sized copies, no slot shares a page with another).
    g.stride = slot_size >= 65536 ? round_up(slot_size, 4096) : round_up(slot_size, 64);
    g.meta_offset = round_up(sizeof(Header), 64);
    g.data_offset = round_up(g.meta_offset + uint64_t{slot_count} * sizeof(SlotMeta), 4096);
    g.total = round_up(g.data_offset + g.stride * slot_count, 4096);
    return g;
}

std::string cstr(const char* s, size_t n) { return std::string(s, strnlen(s, n)); }

TypeId header_type(const Header* h) {
    return TypeId{cstr(h->type_name, sizeof(h->type_name)), h->type_version, h->type_hash};
}

std::string describe(const TypeId& t, bool with_hash) {
    if (!with_hash) return t.str();
    return fmt::format("{} (layout hash {:#018x})", t.str(), t.hash);
}

Result<void> validate_spec(const TopicSpec& s) {
    if (s.type.name.empty() || s.type.name.size() >= sizeof(Header::type_name))
        return make_error("topic {}: type name '{}' must have 1..{} characters", s.topic,
                          s.type.name, sizeof(Header::type_name) - 1);
    if (s.topic.size() >= sizeof(Header::topic))
        return make_error("topic {}: name longer than {} characters", s.topic,
                          sizeof(Header::topic) - 1);
    if (s.slot_count < kMinSlots || s.slot_count > kMaxSlots)
        return make_error("topic {}: slot_count must be in [{}, {}], got {}", s.topic, kMinSlots,
                          kMaxSlots, s.slot_count);
    if (s.slot_size == 0 || s.slot_size > kMaxSlotSize)
        return make_error("topic {}: slot_size must be in [1, {}] bytes, got {}", s.topic,
                          kMaxSlotSize, s.slot_size);
    return ok();
}

void init_header(Header* h, const TopicSpec& s, const Geometry& g) {
    h->owner = pack_owner(shm::self());
    h->layout_version = kLayoutVersion;
    h->header_bytes = static_cast<uint32_t>(g.meta_offset);
    std::memcpy(h->type_name, s.type.name.data(), s.type.name.size());
    h->type_version = s.type.version;
    h->type_hash = s.type.hash;
    std::memcpy(h->topic, s.topic.data(), s.topic.size());
    h->slot_size = s.slot_size;
    h->slot_stride = g.stride;
    h->slot_count = s.slot_count;
    h->meta_offset = g.meta_offset;
    h->data_offset = g.data_offset;
    h->total_bytes = g.total;
    // The mapping is zero-filled: every slot is empty (seq 0), no writer, no readers.
    h->magic.store(kMagic, std::memory_order_release);
}

enum class Existing { kStale, kSame, kRefused, kRetry };

// Judges a segment that was there when we tried to create ours.
Existing judge_existing(const std::string& name, const TopicSpec& spec, Error* why) {
    auto m = shm::Mapping::open(name, false);
    if (!m) return Existing::kRetry;  // vanished or empty (a creator between open and ftruncate)
    if (m->size() < sizeof(Header)) return Existing::kStale;
    const Header* h = reinterpret_cast<const Header*>(m->data());
    if (h->magic.load(std::memory_order_acquire) != kMagic) {
        // Being created right now (creator alive) or left half-made by a crash.
        if (h->owner == 0) return Existing::kRetry;
        if (owner_alive(h->owner)) {
            *why = make_error("segment {} (topic {}) is being created by live pid {}", name,
                              spec.topic, owner_pid(h->owner));
            return Existing::kRefused;
        }
        return Existing::kStale;
    }
    if (h->layout_version != kLayoutVersion) {
        if (owner_alive(h->owner)) {
            *why = make_error("segment {} (topic {}) has ring layout v{} (this program: v{}) and "
                              "is owned by live pid {}", name, spec.topic, h->layout_version,
                              kLayoutVersion, owner_pid(h->owner));
            return Existing::kRefused;
        }
        return Existing::kStale;
    }
    uint64_t me = pack_owner(shm::self());
    uint64_t writer = h->writer.load(std::memory_order_acquire);
    if (h->owner == me) {
        if (header_type(h) == spec.type && h->slot_size == spec.slot_size &&
            h->slot_count == spec.slot_count)
            return Existing::kSame;
        *why = make_error("segment {}: this process created topic {} already as {} x {} bytes of "
                          "{}, now asked for {} x {} bytes of {}", name, spec.topic, h->slot_count,
                          h->slot_size, header_type(h).str(), spec.slot_count, spec.slot_size,
                          spec.type.str());
        return Existing::kRefused;
    }
    if (owner_alive(h->owner)) {
        *why = make_error("segment {} (topic {}) is owned by live launcher pid {}; is another "
                          "launch using shm prefix of this one?", name, spec.topic,
                          owner_pid(h->owner));
        return Existing::kRefused;
    }
    if (writer != 0 && owner_alive(writer)) {
        *why = make_error("segment {} (topic {}): its launcher pid {} is gone but writer pid {} "
                          "still runs; stop it first", name, spec.topic, owner_pid(h->owner),
                          owner_pid(writer));
        return Existing::kRefused;
    }
    return Existing::kStale;
}

}  // namespace

bool owner_alive(uint64_t owner) {
    if (owner == 0 || owner == kReclaiming) return false;
    return shm::alive_low32(owner_pid(owner), static_cast<uint32_t>(owner >> 32));
}

Result<Segment> attach(std::string_view prefix, std::string_view topic, const TypeId* expect,
                       std::string_view role, bool writable) {
    auto name = segment_name(prefix, topic);
    if (!name) return name.error();
    auto m = shm::Mapping::open(*name, writable);
    if (!m)
        return make_error("topic {}: no ring segment {} ({}); the launcher creates it "
                          "(ring::create_segment)", topic, *name, m.error().message);
    if (m->size() < sizeof(Header))
        return make_error("segment {}: {} bytes, too small for a ring header ({} bytes)", *name,
                          m->size(), sizeof(Header));
    Header* h = reinterpret_cast<Header*>(m->data());
    // A launcher may be between creating and initialising it: give it a moment.
    for (int i = 0; i < 100 && h->magic.load(std::memory_order_acquire) != kMagic; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (const uint64_t magic = h->magic.load(std::memory_order_acquire); magic != kMagic)
        return make_error("segment {} (topic {}) is not an initialised ring: magic {:#018x} "
                          "(expected {:#018x})", *name, topic, magic, kMagic);
    if (h->layout_version != kLayoutVersion)
        return make_error("segment {} (topic {}) has ring layout v{}, this {} speaks v{}; rebuild "
                          "and relaunch", *name, topic, h->layout_version, role, kLayoutVersion);
    // Read each geometry field once: a header changing under us cannot pass one check and
    // then be used with another value.
    const uint32_t count = h->slot_count;
    const uint64_t size = h->slot_size, stride = h->slot_stride, total = h->total_bytes;
    const uint64_t meta_off = h->meta_offset, data_off = h->data_offset;
    if (count < kMinSlots || count > kMaxSlots)
        return make_error("segment {} (topic {}): corrupt header: slot_count {} (expected {}..{})",
                          *name, topic, count, kMinSlots, kMaxSlots);
    if (size == 0 || size > kMaxSlotSize)
        return make_error("segment {} (topic {}): corrupt header: slot_size {} (expected 1..{})",
                          *name, topic, size, kMaxSlotSize);
    Geometry g = geometry(size, count);
    if (stride != g.stride || meta_off != g.meta_offset || data_off != g.data_offset ||
        total != g.total || m->size() < g.total)
        return make_error("segment {} (topic {}): corrupt header: stride {}, meta at {}, data at "
                          "{}, total {} bytes, mapped {} (expected stride {}, meta at {}, data at "
                          "{}, total {})", *name, topic, stride, meta_off, data_off, total,
                          m->size(), g.stride, g.meta_offset, g.data_offset, g.total);
    if (h->header_bytes != g.meta_offset)
        return make_error("segment {} (topic {}): corrupt header: header_bytes {} (expected {})",
                          *name, topic, h->header_bytes, g.meta_offset);
    if (const std::string t = cstr(h->topic, sizeof(h->topic)); t != topic)
        return make_error("segment {} (topic {}): corrupt header: topic '{}' (expected '{}')",
                          *name, topic, t, topic);
    TypeId have = header_type(h);
    if (expect && !(have == *expect)) {
        bool same_label = have.name == expect->name && have.version == expect->version;
        return make_error("topic {} holds {}, {} expects {}", topic, describe(have, same_label),
                          role, describe(*expect, same_label));
    }
    Segment s;
    s.h = h;
    s.meta = reinterpret_cast<SlotMeta*>(m->data() + g.meta_offset);
    s.data = m->data() + g.data_offset;
    s.slot_count = count;
    s.slot_size = size;
    s.slot_stride = g.stride;
    s.meta_offset = g.meta_offset;
    s.data_offset = g.data_offset;
    s.total_bytes = g.total;
    std::memcpy(s.identity.data(), h, s.identity.size());
    s.type = std::move(have);
    s.topic = std::string(topic);
    s.map = std::move(m).value();
    return s;
}

uint32_t sweep_dead_readers(Header* h) {
    uint32_t n = 0;
    uint32_t high = std::min(h->reader_high.load(std::memory_order_acquire), kMaxReaders);
    for (uint32_t i = 0; i < high; ++i) {
        ReaderEntry& e = h->readers[i];
        uint64_t o = e.owner.load(std::memory_order_acquire);
        if (o == 0 || o == kReclaiming || owner_alive(o)) continue;
        if (!e.owner.compare_exchange_strong(o, kReclaiming)) continue;
        e.active.store(0, std::memory_order_relaxed);
        clear_reader_entry(e);
        e.owner.store(0, std::memory_order_release);
        ++n;
    }
    if (n > 0 && h->writer_waiting.load()) {
        // A lockstep writer may be waiting on a claim that just went away.
        h->ack_word.fetch_add(1);
        shm::futex_wake(&h->ack_word);
    }
    return n;
}

}  // namespace detail

using namespace detail;

std::string TypeId::str() const { return fmt::format("{} v{}", name, version); }

uint32_t recommended_slot_count(uint32_t readers, uint32_t samples_held_per_reader) {
    return std::clamp(readers * samples_held_per_reader + 2, kMinSlots, kMaxSlots);
}

Result<std::string> segment_name(std::string_view prefix, std::string_view topic) {
    if (prefix.empty()) return make_error("shm prefix is empty");
    for (char c : prefix)
        if (!name_char(c))
            return make_error("shm prefix '{}': character '{}' not allowed (use A-Z a-z 0-9 _ -)",
                              prefix, c);
    if (topic.empty() || topic.front() == '/' || topic.back() == '/' ||
        topic.find("//") != std::string_view::npos)
        return make_error("topic '{}': must be non-empty names joined by single '/'", topic);
    std::string name = "/holo.";
    name += prefix;
    name += '.';
    for (char c : topic) {
        if (c == '/') {
            name += '.';
        } else if (name_char(c)) {
            name += c;
        } else {
            return make_error("topic '{}': character '{}' not allowed (use A-Z a-z 0-9 _ - /)",
                              topic, c);
        }
    }
    if (name.size() > 250) return make_error("topic '{}': shm name {} is too long", topic, name);
    return name;
}

uint64_t segment_bytes(const TopicSpec& spec) {
    return geometry(spec.slot_size, spec.slot_count).total;
}

Result<uint64_t> shm_free_bytes() { return shm::free_bytes(shm::kShmDir); }

Result<void> check_shm_space(std::span<const TopicSpec> specs) {
    uint64_t need = 0;
    for (const auto& s : specs) need += segment_bytes(s);
    auto free = shm_free_bytes();
    if (!free) return free.error();
    if (need > *free)
        return make_error("{} topics need {:.1f} MiB of shared memory, {} has {:.1f} MiB free "
                          "(raise the tmpfs size or shrink slot sizes/counts)", specs.size(),
                          need / 1048576.0, shm::kShmDir, *free / 1048576.0);
    return ok();
}

Result<void> create_segment(std::string_view prefix, const TopicSpec& spec,
                            const shm::ShmAccess& access) {
    auto name = segment_name(prefix, spec.topic);
    if (!name) return name.error();
    if (auto v = validate_spec(spec); !v) return v.error();
    Geometry g = geometry(spec.slot_size, spec.slot_count);
    for (int attempt = 0; attempt < 200; ++attempt) {
        bool existed = false;
        auto m = shm::Mapping::create(*name, g.total, &existed, access);
        if (m) {
            init_header(reinterpret_cast<Header*>(m->data()), spec, g);
            return ok();
        }
        if (!existed) {
            auto free = shm_free_bytes();
            return make_error("topic {}: {} ({} bytes needed, {} free in {})", spec.topic,
                              m.error().message, g.total, free ? *free : 0, shm::kShmDir);
        }
        Error why;
        switch (judge_existing(*name, spec, &why)) {
            case Existing::kSame: return ok();
            case Existing::kRefused: return why;
            case Existing::kStale:
                if (auto u = shm::unlink(*name); !u) return u.error();
                break;
            case Existing::kRetry:
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
                break;
        }
    }
    return make_error("segment {} (topic {}): could not create it (kept changing under us)", *name,
                      spec.topic);
}

Result<void> remove_segment(std::string_view prefix, std::string_view topic) {
    auto name = segment_name(prefix, topic);
    if (!name) return name.error();
    return shm::unlink(*name);
}

namespace {
TopicStats stats_of(const Segment& s, const std::string& name) {
    const Header* h = s.h;
    TopicStats t;
    t.topic = cstr(h->topic, sizeof(h->topic));
    t.segment = name;
    t.type = s.type;
    t.slot_size = s.slot_size;
    t.slot_count = s.slot_count;
    t.owner_pid = owner_pid(h->owner);
    uint64_t w = h->writer.load();
    t.writer_pid = w ? owner_pid(w) : 0;
    t.writer_alive = w != 0 && owner_alive(w);
    t.published = h->published.load();
    t.last_publish_ns = h->last_publish_ns.load();
    t.writer_drops = h->writer_drops.load();
    t.writer_timeouts = h->writer_timeouts.load();
    uint32_t high = std::min(h->reader_high.load(), kMaxReaders);
    for (uint32_t i = 0; i < high; ++i) {
        const ReaderEntry& e = h->readers[i];
        uint64_t o = e.owner.load();
        if (o == 0 || o == kReclaiming || !e.active.load() || !owner_alive(o)) continue;
        ++t.readers_attached;
        if (e.mode.load() == static_cast<uint32_t>(Mode::kLockstep)) ++t.lockstep_readers;
        t.delivered += e.delivered.load();
        t.missed += e.missed.load();
        t.torn_discarded += e.torn.load();
        t.reader_timeouts += e.timeouts.load();
        t.reader_faults += e.faults.load();
    }
    return t;
}
}  // namespace

Result<TopicStats> topic_stats(std::string_view prefix, std::string_view topic) {
    auto s = attach(prefix, topic, nullptr, "monitor", false);
    if (!s) return s.error();
    return stats_of(*s, s->map.name());
}

Result<std::vector<TopicStats>> list_topics(std::string_view prefix, bool unreadable) {
    auto probe = segment_name(prefix, "x");
    if (!probe) return probe.error();
    std::string head = probe->substr(1, probe->size() - 2);  // "holo.<prefix>."
    auto names = shm::list(head);
    if (!names) return names.error();
    std::vector<TopicStats> out;
    for (const auto& n : *names) {
        auto m = shm::Mapping::open(n, false);
        if (!m) continue;  // removed meanwhile, or being created
        // The topic as the header names it, else as the segment name spells it ('.' -> '/').
        std::string topic = n.substr(head.size() + 1);
        std::replace(topic.begin(), topic.end(), '.', '/');
        if (m->size() >= sizeof(Header)) {
            const Header* h = reinterpret_cast<const Header*>(m->data());
            const std::string named = cstr(h->topic, sizeof(h->topic));
            auto spelled = segment_name(prefix, named);
            if (h->magic.load() == kMagic && h->layout_version == kLayoutVersion && spelled &&
                *spelled == n)
                topic = named;
        }
        auto s = attach(prefix, topic, nullptr, "monitor", false);
        if (s) {
            out.push_back(stats_of(*s, n));
            continue;
        }
        if (!unreadable) continue;
        TopicStats bad;
        bad.topic = topic;
        bad.segment = n;
        bad.problem = s.error().message;
        out.push_back(std::move(bad));
    }
    std::sort(out.begin(), out.end(),
              [](const TopicStats& a, const TopicStats& b) { return a.topic < b.topic; });
    return out;
}

}  // namespace holo::ring
