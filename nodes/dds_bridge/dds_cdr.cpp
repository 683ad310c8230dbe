#include "nodes/dds_bridge/dds_cdr.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <type_traits>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>

namespace holo::dds {

namespace {

// ---- sertype / serdata: a sample is its serialised bytes ----------------------------------------

/// A sample as DDS holds it: the CDR bytes, encapsulation header included, padded to 4 bytes.
struct RawSerdata {
    ddsi_serdata c;  // first: Cyclone hands us &c
    Bytes bytes;
};
static_assert(std::is_standard_layout_v<RawSerdata>, "RawSerdata* must be interconvertible with &c");

struct RawSertype {
    ddsi_sertype c;
};

RawSerdata* raw(const ddsi_serdata* d) { return reinterpret_cast<RawSerdata*>(const_cast<ddsi_serdata*>(d)); }

RawSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind) {
    auto* d = new RawSerdata;
    ddsi_serdata_init(&d->c, type, kind);
    d->c.hash = type ? type->serdata_basehash : 0;  // keyless: one instance
    return d;
}

// Keyless topics: every sample belongs to the one instance, so keys always compare equal.
bool sd_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }
uint32_t sd_get_size(const ddsi_serdata* d) { return static_cast<uint32_t>(raw(d)->bytes.size()); }

ddsi_serdata* sd_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* frag, size_t size) {
    RawSerdata* d = new_serdata(type, kind);
    d->bytes.resize(size);
    size_t off = 0;
    // Fragments arrive as a chain of byte ranges [min, maxp1); they may overlap: copy what is new.
    for (; frag; frag = frag->nextfrag) {
        if (frag->maxp1 <= off) continue;
        const auto* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
        const size_t end = frag->maxp1 < size ? frag->maxp1 : size;
        std::memcpy(d->bytes.data() + off, payload + (off - frag->min), end - off);
        off = end;
    }
    d->bytes.resize(off);
    return &d->c;
}

ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                              const ddsrt_iovec_t* iov, size_t size) {
    RawSerdata* d = new_serdata(type, kind);
    d->bytes.reserve(size);
    for (ddsrt_msg_iovlen_t i = 0; i < niov; ++i) {
        const auto* b = static_cast<const uint8_t*>(iov[i].iov_base);
        d->bytes.insert(d->bytes.end(), b, b + iov[i].iov_len);
    }
    return &d->c;
}

ddsi_serdata* sd_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash*) { return &new_serdata(type, SDK_KEY)->c; }

/// dds_write(writer, const Bytes*): the sample is a Bytes holding CDR.
ddsi_serdata* sd_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
    RawSerdata* d = new_serdata(type, kind);
    if (kind == SDK_DATA) d->bytes = *static_cast<const Bytes*>(sample);
    return &d->c;
}

void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
    std::memcpy(buf, raw(d)->bytes.data() + off, sz);
}

ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
    ref->iov_base = raw(d)->bytes.data() + off;
    ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
    return ddsi_serdata_ref(d);
}

void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool sd_to_sample(const ddsi_serdata* d, void* sample, void**, void*) {
    if (sample) *static_cast<Bytes*>(sample) = raw(d)->bytes;
    return true;
}

ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
    RawSerdata* u = new_serdata(d->type, SDK_KEY);
    u->c.type = nullptr;
    return &u->c;
}

bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) { return true; }
void sd_free(ddsi_serdata* d) { delete raw(d); }

size_t sd_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
    return static_cast<size_t>(std::snprintf(buf, size, "(%zu CDR bytes)", raw(d)->bytes.size()));
}

void sd_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof(*buf)); }

const ddsi_serdata_ops kSerdataOps = {
    sd_eqkey, sd_get_size, sd_from_ser, sd_from_ser_iov, sd_from_keyhash, sd_from_sample, sd_to_ser,
    sd_to_ser_ref, sd_to_ser_unref, sd_to_sample, sd_to_untyped, sd_untyped_to_sample, sd_free, sd_print,
    sd_get_keyhash,
#ifdef DDS_HAS_SHM
    nullptr, nullptr,
#endif
};

void st_free(ddsi_sertype* t) {
    ddsi_sertype_fini(t);
    delete reinterpret_cast<RawSertype*>(t);
}
void st_zero_samples(const ddsi_sertype*, void*, size_t) {}
// Typed dds_read/dds_take are never used on these topics (the bridge takes serdata with
// dds_takecdr); reaching this is a bug, not bad input.
void st_realloc_samples(void**, const ddsi_sertype*, void*, size_t, size_t) {
    std::fprintf(stderr, "dds_cdr: typed reads are not supported on raw CDR topics\n");
    std::abort();
}
void st_free_samples(const ddsi_sertype*, void**, size_t, dds_free_op_t) {}
bool st_equal(const ddsi_sertype*, const ddsi_sertype*) { return true; }  // name and ops already equal
uint32_t st_hash(const ddsi_sertype*) { return 0; }

const ddsi_sertype_ops kSertypeOps = {
    ddsi_sertype_v0, nullptr, st_free, st_zero_samples, st_realloc_samples, st_free_samples, st_equal,
    st_hash,
    nullptr,  // type_id: no XTypes type information; peers match on the type name (as with rmw_cyclonedds)
    nullptr,  // type_map
    nullptr,  // type_info
    nullptr,  // derive_sertype: one data representation, XCDR1
    nullptr,  // get_serialized_size (loans only)
    nullptr,  // serialize_into (loans only)
};

ddsi_sertype* new_sertype(const std::string& type_name) {
    auto* t = new RawSertype;
    std::memset(&t->c, 0, sizeof(t->c));
    ddsi_sertype_init(&t->c, type_name.c_str(), &kSertypeOps, &kSerdataOps, /*topickind_no_key=*/true);
    t->c.allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
    return &t->c;
}

// ---- QoS and topics -----------------------------------------------------------------------------

struct QosHandle {
    dds_qos_t* q = dds_create_qos();
    ~QosHandle() { dds_delete_qos(q); }
};

void fill_qos(dds_qos_t* q, const Qos& qos, bool reader) {
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(q, 1, xcdr1);
    if (qos.profile == QosProfile::kSensor) {
        dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
        dds_qset_history(q, DDS_HISTORY_KEEP_LAST, static_cast<int32_t>(qos.depth));
        return;
    }
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(qos.max_blocking.count()));
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    // No resource limits: a reader whose KEEP_ALL history is full blocks Cyclone's delivery
    // thread, which serves every reader of the domain, so one slow topic would stall the others
    // (the two-launch test deadlocked that way). dds_bridge bounds what is in flight itself.
    (void)reader;
}

struct TopicHandle {
    dds_entity_t id;
    const ddsi_sertype* sertype;  // the one the domain uses (an equal registered one replaces ours)
};

Result<TopicHandle> create_topic(Participant& p, const std::string& topic, std::string_view type_name) {
    ddsi_sertype* st = new_sertype(std::string(type_name));
    const dds_entity_t t = dds_create_topic_sertype(p.id(), topic.c_str(), &st, nullptr, nullptr, nullptr);
    if (t < 0) {
        st_free(st);
        return make_error("DDS topic {} ({}): {}", topic, type_name, dds_strretcode(t));
    }
    return TopicHandle{t, st};
}

void delete_entity(int32_t& id) {
    if (id > 0) dds_delete(id);  // a child of a deleted participant is gone already: harmless error
    id = 0;
}

}  // namespace

Result<std::string> dds_type_name(std::string_view ros_type) {
    const size_t a = ros_type.find('/');
    const size_t b = a == std::string_view::npos ? a : ros_type.find('/', a + 1);
    if (b == std::string_view::npos || ros_type.substr(a + 1, b - a - 1) != "msg" || b + 1 >= ros_type.size())
        return make_error("'{}' is no ROS 2 message type (expected pkg/msg/Type)", ros_type);
    return fmt::format("{}::msg::dds_::{}_", ros_type.substr(0, a), ros_type.substr(b + 1));
}

Result<std::string> dds_topic_name(std::string_view name) {
    bool word_start = true;
    for (char c : name) {
        const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
        if (c == '/') {
            if (word_start) return make_error("'{}': empty name component", name);
            word_start = true;
            continue;
        }
        if (!alnum && c != '_')
            return make_error("'{}': ROS 2 topic names allow [A-Za-z0-9_] and '/', found '{}'", name, c);
        if (word_start && c >= '0' && c <= '9')
            return make_error("'{}': a ROS 2 name component may not start with a digit", name);
        word_start = false;
    }
    if (name.empty() || word_start) return make_error("'{}': empty name component", name);
    return "rt/" + std::string(name);
}

// ---- entities -----------------------------------------------------------------------------------

Result<Participant> Participant::create(uint32_t domain_id, const std::string& config) {
    const dds_entity_t dom = dds_create_domain(domain_id, config.c_str());
    if (dom < 0)
        return make_error("DDS domain {}: {} (is the Cyclone configuration valid?)", domain_id, dds_strretcode(dom));
    const dds_entity_t pp = dds_create_participant(domain_id, nullptr, nullptr);
    if (pp < 0) {
        dds_delete(dom);
        return make_error("DDS participant on domain {}: {}", domain_id, dds_strretcode(pp));
    }
    return Participant(pp, dom);
}

Participant& Participant::operator=(Participant&& o) noexcept {
    if (this != &o) {
        this->~Participant();
        id_ = o.id_;
        domain_ = o.domain_;
        o.id_ = o.domain_ = 0;
    }
    return *this;
}

Participant::~Participant() {
    delete_entity(id_);
    delete_entity(domain_);
}

Result<Writer> Writer::create(Participant& p, std::string_view topic, std::string_view type_name, const Qos& qos) {
    auto t = create_topic(p, std::string(topic), type_name);
    if (!t) return t.error();
    QosHandle q;
    fill_qos(q.q, qos, false);
    const dds_entity_t w = dds_create_writer(p.id(), t->id, q.q, nullptr);
    if (w < 0) return make_error("DDS writer on {}: {}", topic, dds_strretcode(w));
    return Writer(w, t->sertype, std::string(topic));
}

Writer& Writer::operator=(Writer&& o) noexcept {
    if (this != &o) {
        delete_entity(id_);
        id_ = o.id_;
        sertype_ = o.sertype_;
        topic_ = std::move(o.topic_);
        o.id_ = 0;
    }
    return *this;
}

Writer::~Writer() { delete_entity(id_); }

Result<void> Writer::write(Bytes&& cdr) {
    if (cdr.size() < 4) return make_error("{}: {} bytes is no CDR sample", topic_, cdr.size());
    // Pad to 4 bytes; the encapsulation options' low 2 bits say how many (DDS-XTypes 7.6.3.1.2).
    const size_t pad = (4 - cdr.size() % 4) % 4;
    cdr.resize(cdr.size() + pad, 0);
    cdr[3] = static_cast<uint8_t>((cdr[3] & ~3u) | pad);
    RawSerdata* d = new_serdata(static_cast<const ddsi_sertype*>(sertype_), SDK_DATA);
    d->bytes = std::move(cdr);
    d->c.timestamp.v = dds_time();
    const dds_return_t rc = dds_writecdr(id_, &d->c);  // takes the reference
    if (rc < 0) return make_error("{}: {}", topic_, dds_strretcode(rc));
    return {};
}

uint32_t Writer::matched() const {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(id_, &st) < 0) return 0;
    return st.current_count;
}

Result<Reader> Reader::create(Participant& p, std::string_view topic, std::string_view type_name, const Qos& qos) {
    auto t = create_topic(p, std::string(topic), type_name);
    if (!t) return t.error();
    QosHandle q;
    fill_qos(q.q, qos, true);
    const dds_entity_t r = dds_create_reader(p.id(), t->id, q.q, nullptr);
    if (r < 0) return make_error("DDS reader on {}: {}", topic, dds_strretcode(r));
    return Reader(r, std::string(topic));
}

Reader& Reader::operator=(Reader&& o) noexcept {
    if (this != &o) {
        delete_entity(id_);
        id_ = o.id_;
        topic_ = std::move(o.topic_);
        o.id_ = 0;
    }
    return *this;
}

Reader::~Reader() { delete_entity(id_); }

std::optional<Bytes> Reader::take() {
    for (;;) {
        ddsi_serdata* sd = nullptr;
        dds_sample_info_t info;
        const dds_return_t n = dds_takecdr(id_, &sd, 1, &info, DDS_ANY_STATE);
        if (n <= 0) return std::nullopt;
        const bool valid = info.valid_data;
        std::optional<Bytes> out;
        if (valid) out = std::move(raw(sd)->bytes);
        ddsi_serdata_unref(sd);
        if (valid) return out;  // else: an instance state change (a writer went away); skip it
    }
}

uint32_t Reader::matched() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(id_, &st) < 0) return 0;
    return st.current_count;
}

uint64_t Reader::lost() const {
    dds_sample_lost_status_t lost{};
    dds_sample_rejected_status_t rej{};
    uint64_t n = 0;
    if (dds_get_sample_lost_status(id_, &lost) >= 0) n += lost.total_count;
    if (dds_get_sample_rejected_status(id_, &rej) >= 0) n += rej.total_count;
    return n;
}

Result<WaitSet> WaitSet::create(Participant& p, const std::vector<const Reader*>& readers) {
    const dds_entity_t ws = dds_create_waitset(p.id());
    if (ws < 0) return make_error("DDS waitset: {}", dds_strretcode(ws));
    WaitSet out(ws);
    for (const Reader* r : readers) {
        const dds_entity_t rc = dds_create_readcondition(r->id(), DDS_ANY_STATE);
        if (rc < 0) return make_error("DDS read condition on {}: {}", r->topic(), dds_strretcode(rc));
        if (const dds_return_t a = dds_waitset_attach(ws, rc, rc); a < 0)
            return make_error("DDS waitset attach {}: {}", r->topic(), dds_strretcode(a));
    }
    return out;
}

WaitSet& WaitSet::operator=(WaitSet&& o) noexcept {
    if (this != &o) {
        delete_entity(id_);
        id_ = o.id_;
        o.id_ = 0;
    }
    return *this;
}

WaitSet::~WaitSet() { delete_entity(id_); }

bool WaitSet::wait(std::chrono::nanoseconds timeout) {
    return dds_waitset_wait(id_, nullptr, 0, static_cast<dds_duration_t>(timeout.count())) > 0;
}

}  // namespace holo::dds
