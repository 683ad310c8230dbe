#include "nodes/dds_bridge/slot_codec.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>

#include "msgs/camera.hpp"
#include "msgs/foreground.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/render.hpp"
#include "shared/bag/cdr.hpp"
#include "shared/bag/ros2.hpp"

namespace holo::dds_bridge {

namespace {

/// What part i of a mirrored type rebuilds (the order is ros_mirror's).
struct Role {
    enum Kind { kPlane, kCameraInfo, kCloud } kind;
    size_t plane_at = 0;  ///< kPlane: offset of the msgs::Plane record inside the fixed struct
};

struct Layout {
    size_t fixed = 0;          ///< sizeof(M)
    std::vector<Role> roles;   ///< one per mirror part
};

template <typename M>
bool is(const bag::SlotType& t) {
    return t == bag::slot_type_of<M>();
}

Role plane(size_t at) { return {Role::kPlane, at}; }
constexpr Role kInfo{Role::kCameraInfo, 0};

/// nullopt: no layout for this type (it crosses as the meta alone).
std::optional<Layout> layout_of(const bag::SlotType& t) {
    using namespace msgs;
    if (is<RgbdFrame>(t))
        return Layout{sizeof(RgbdFrame), {plane(offsetof(RgbdFrame, color)), plane(offsetof(RgbdFrame, depth)), kInfo}};
    if (is<MaskFrame>(t))
        return Layout{sizeof(MaskFrame), {plane(offsetof(MaskFrame, color)), plane(offsetof(MaskFrame, depth)),
                                          plane(offsetof(MaskFrame, mask)), kInfo}};
    if (is<ForegroundFrame>(t))
        return Layout{sizeof(ForegroundFrame),
                      {plane(offsetof(ForegroundFrame, color)), plane(offsetof(ForegroundFrame, depth)),
                       plane(offsetof(ForegroundFrame, mask)), plane(offsetof(ForegroundFrame, confidence)), kInfo}};
    if (is<FlowFrame>(t)) return Layout{sizeof(FlowFrame), {plane(offsetof(FlowFrame, flow))}};
    if (is<HdrViews>(t)) {
        Layout l{sizeof(HdrViews), {}};
        for (int k = 0; k < kViewCount; ++k) l.roles.push_back(plane(offsetof(HdrViews, views) + k * sizeof(Plane)));
        for (int k = 0; k < kViewCount; ++k) l.roles.push_back(plane(offsetof(HdrViews, coverage) + k * sizeof(Plane)));
        return l;
    }
    if (is<DisplayFrame>(t)) return Layout{sizeof(DisplayFrame), {plane(offsetof(DisplayFrame, image))}};
    if (is<PointCloud>(t)) return Layout{sizeof(PointCloud), {{Role::kCloud, 0}}};
    return std::nullopt;
}

/// The layout, only when it agrees with ros_mirror's parts (a type added there but not here
/// crosses as the meta alone rather than being rebuilt wrongly).
std::optional<Layout> checked_layout(const bag::SlotType& t) {
    auto l = layout_of(t);
    if (!l || l->roles.size() != bag::mirror_parts(t).size()) return std::nullopt;
    return l;
}

void write_header(bag::cdr::Writer& w, int64_t stamp_ns, std::string_view frame_id) {
    const bag::ros2::Stamp s = bag::ros2::to_stamp(stamp_ns);
    w.i32(s.sec);
    w.u32(s.nanosec);
    w.str(frame_id);
}

Bytes encode_meta(const bag::SlotType& t, const msgs::Header& h, ByteSpan slot, size_t fixed, uint32_t mask,
                  uint64_t sender_frame) {
    Bytes out;
    bag::cdr::Writer w(out);
    write_header(w, h.stamp_ns, std::string_view(h.frame_id, strnlen(h.frame_id, sizeof(h.frame_id))));
    w.str(t.name);
    w.u32(t.version);
    w.u32(static_cast<uint32_t>(t.hash));
    w.u32(static_cast<uint32_t>(t.hash >> 32));
    w.u32(static_cast<uint32_t>(slot.size()));
    w.u32(mask);
    w.bytes(slot.first(fixed));
    w.u32(static_cast<uint32_t>(sender_frame));
    w.u32(static_cast<uint32_t>(sender_frame >> 32));
    return out;
}

Result<void> put_plane(const msgs::Plane& p, ByteSpan cdr, std::span<std::byte> slot, size_t fixed, size_t size) {
    auto img = bag::ros2::decode_image(cdr);
    if (!img) return img.error();
    const std::string_view want = msgs::encoding_name(p.encoding);
    if (img->width != p.width || img->height != p.height || img->step != p.step || img->encoding != want)
        return make_error("image {}x{} step {} '{}' does not match the plane record {}x{} step {} '{}'", img->width,
                          img->height, img->step, img->encoding, p.width, p.height, p.step, want);
    const size_t bytes = size_t{p.step} * p.height;
    if (img->data.size() != bytes || p.offset < fixed || !msgs::plane_fits(p, size))
        return make_error("plane of {} bytes at offset {} does not fit a {}-byte message", img->data.size(), p.offset,
                          size);
    std::memcpy(slot.data() + p.offset, img->data.data(), bytes);
    return {};
}

Result<void> put_cloud(const msgs::PointCloud& pc, ByteSpan cdr, std::span<std::byte> slot, size_t size) {
    auto c = bag::ros2::decode_point_cloud2(cdr);
    if (!c) return c.error();
    const uint64_t bytes = uint64_t{pc.count} * sizeof(msgs::CloudPoint);
    if (c->width != pc.count || c->point_step != bag::ros2::kPointStep || c->data.size() != size_t{pc.count} * c->point_step)
        return make_error("PointCloud2 of {} points ({} bytes, step {}) does not match the meta's {} points",
                          c->width, c->data.size(), c->point_step, pc.count);
    if (pc.points_offset < sizeof(msgs::PointCloud) || pc.points_offset > size || bytes > size - pc.points_offset)
        return make_error("{} points at offset {} do not fit a {}-byte message", pc.count, pc.points_offset, size);
    const uint8_t* src = c->data.data();
    std::byte* dst = slot.data() + pc.points_offset;
    for (uint32_t i = 0; i < pc.count; ++i, src += bag::ros2::kPointStep, dst += sizeof(msgs::CloudPoint)) {
        msgs::CloudPoint q{};  // the inverse of ros2::encode_point_cloud's field table
        std::memcpy(&q.x, src + 0, 4);
        std::memcpy(&q.y, src + 4, 4);
        std::memcpy(&q.z, src + 8, 4);
        q.b = src[12];
        q.g = src[13];
        q.r = src[14];
        std::memcpy(&q.radius, src + 16, 4);
        std::memcpy(&q.u, src + 20, 2);
        std::memcpy(&q.v, src + 22, 2);
        q.camera = src[24];
        q.expanded = src[25];
        std::memcpy(dst, &q, sizeof q);
    }
    return {};
}

/// Zeroes the bytes between the fixed struct, the planes and the end, so a rebuilt slot holds
/// nothing but what was sent (the sender's padding is not sent).
void zero_gaps(std::span<std::byte> slot, size_t fixed, size_t size, std::vector<std::pair<size_t, size_t>> used) {
    std::sort(used.begin(), used.end());
    size_t at = fixed;
    for (auto [off, len] : used) {
        if (off > at) std::memset(slot.data() + at, 0, off - at);
        at = std::max(at, off + len);
    }
    if (size > at) std::memset(slot.data() + at, 0, size - at);
}

}  // namespace

std::vector<Part> parts_of(const bag::SlotType& t) {
    std::vector<Part> out;
    if (checked_layout(t)) {
        for (const bag::MirrorPart& p : bag::mirror_parts(t))
            out.push_back({std::string(p.suffix), std::string(p.type->name), p.type != &bag::ros2::kCameraInfo});
    }
    out.push_back({std::string(kMetaSuffix), std::string(kMetaType), true});
    return out;
}

Result<void> encode(const bag::SlotType& t, ByteSpan slot, std::vector<Bytes>& out, uint64_t sender_frame) {
    const auto layout = checked_layout(t);
    const size_t fixed = layout ? layout->fixed : slot.size();
    if (slot.size() < sizeof(msgs::Header) || slot.size() < fixed)
        return make_error("a {}-byte slot is shorter than {} ({} bytes)", slot.size(), t.name, fixed);
    out.resize(layout ? layout->roles.size() + 1 : 1);
    uint32_t mask = 0;
    if (layout) {
        if (!bag::mirror(t, slot, out)) return make_error("{}: a plane or the points lie outside the {}-byte slot",
                                                          t.name, slot.size());
        out.resize(layout->roles.size() + 1);
        for (size_t i = 0; i < layout->roles.size(); ++i)
            if (!out[i].empty()) mask |= 1u << i;
    }
    msgs::Header h;
    std::memcpy(&h, slot.data(), sizeof h);
    out.back() = encode_meta(t, h, slot, fixed, mask, sender_frame);
    return {};
}

Result<Meta> decode_meta(ByteSpan cdr) {
    bag::cdr::Reader r(cdr);
    Meta m;
    bag::ros2::Stamp s;
    s.sec = r.i32();
    s.nanosec = r.u32();
    m.stamp_ns = bag::ros2::from_stamp(s);
    m.frame_id = r.str();
    m.type.name = r.str();
    m.type.version = r.u32();
    const uint64_t lo = r.u32();
    const uint64_t hi = r.u32();
    m.type.hash = lo | (hi << 32);
    m.slot_bytes = r.u32();
    m.parts_mask = r.u32();
    m.fixed = r.bytes();
    const uint64_t flo = r.u32();
    const uint64_t fhi = r.u32();
    m.sender_frame = flo | (fhi << 32);
    if (!r.ok()) return make_error("{}: CDR data too short ({} bytes)", kMetaType, cdr.size());
    return m;
}

Result<size_t> decode(const bag::SlotType& ring_type, std::span<const Bytes* const> parts, std::span<std::byte> slot) {
    if (parts.empty() || !parts.back()) return make_error("no {}", kMetaType);
    auto meta = decode_meta(*parts.back());
    if (!meta) return meta.error();
    if (!(meta->type == ring_type))
        return make_error("the sender's type {} v{} ({:016x}) is not the ring's {} v{} ({:016x})", meta->type.name,
                          meta->type.version, meta->type.hash, ring_type.name, ring_type.version, ring_type.hash);
    const size_t size = meta->slot_bytes;
    if (size > slot.size()) return make_error("a {}-byte message does not fit {}-byte slots", size, slot.size());
    const auto layout = checked_layout(ring_type);
    const size_t fixed = layout ? layout->fixed : size;
    if (meta->fixed.size() != fixed || size < fixed)
        return make_error("the meta's fixed struct has {} bytes, {} needs {} (message {} bytes)", meta->fixed.size(),
                          ring_type.name, fixed, size);
    std::memcpy(slot.data(), meta->fixed.data(), fixed);
    if (!layout) return size;
    if (parts.size() != layout->roles.size() + 1) return make_error("{} parts, {} has {}", parts.size() - 1,
                                                                    ring_type.name, layout->roles.size());
    std::vector<std::pair<size_t, size_t>> used;
    for (size_t i = 0; i < layout->roles.size(); ++i) {
        const Role& role = layout->roles[i];
        if (role.kind == Role::kCameraInfo) continue;  // the fixed struct has the calibration
        msgs::Plane p{};
        if (role.kind == Role::kPlane) std::memcpy(&p, slot.data() + role.plane_at, sizeof p);
        const bool expected = (meta->parts_mask >> i) & 1u;
        if (!expected) {
            if (role.kind == Role::kPlane && p.offset != 0) return make_error("part {} is absent but its plane is not", i);
            continue;
        }
        if (!parts[i]) return make_error("part {} is missing", i);
        if (role.kind == Role::kPlane) {
            if (auto r = put_plane(p, *parts[i], slot, fixed, size); !r) return make_error("part {}: {}", i, r.error().message);
            used.emplace_back(p.offset, size_t{p.step} * p.height);
        } else {
            msgs::PointCloud pc;
            std::memcpy(&pc, slot.data(), sizeof pc);
            if (auto r = put_cloud(pc, *parts[i], slot, size); !r) return make_error("points: {}", r.error().message);
            used.emplace_back(pc.points_offset, size_t{pc.count} * sizeof(msgs::CloudPoint));
        }
    }
    zero_gaps(slot, fixed, size, std::move(used));
    return size;
}

Bytes encode_credit(uint64_t frames) {
    // As bag::cdr::Writer would write it (the encapsulation header, two aligned uint32), spelt
    // out: GCC 12 warns falsely (-Warray-bounds) on the Writer's inserts into a 4-byte vector.
    Bytes out = {0x00, 0x01, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0, 0};
    const uint32_t lo = static_cast<uint32_t>(frames), hi = static_cast<uint32_t>(frames >> 32);
    std::memcpy(out.data() + 4, &lo, 4);
    std::memcpy(out.data() + 8, &hi, 4);
    return out;
}

std::optional<uint64_t> decode_credit(ByteSpan cdr) {
    bag::cdr::Reader r(cdr);
    const uint64_t lo = r.u32();
    const uint64_t hi = r.u32();
    if (!r.ok()) return std::nullopt;
    return lo | (hi << 32);
}

std::optional<int64_t> part_stamp(ByteSpan cdr) {
    if (cdr.size() < 12 || cdr[0] != 0x00 || cdr[1] != 0x01) return std::nullopt;
    bag::ros2::Stamp s;
    std::memcpy(&s.sec, cdr.data() + 4, 4);
    std::memcpy(&s.nanosec, cdr.data() + 8, 4);
    return bag::ros2::from_stamp(s);
}

Assembler::Assembler(std::vector<Part> parts, size_t max_pending) : parts_(std::move(parts)), max_pending_(max_pending) {}

bool Assembler::complete(const Pending& p) const {
    if (!p.have_meta) return false;
    for (size_t i = 0; i + 1 < parts_.size(); ++i)
        if (parts_[i].needed && ((p.mask >> i) & 1u) && !p.parts[i]) return false;
    return true;
}

size_t Assembler::holding(size_t i) const {
    size_t n = 0;
    for (const Pending& p : pending_) n += p.parts[i].has_value();
    return n;
}

std::optional<std::vector<Bytes>> Assembler::add(size_t i, Bytes&& cdr) {
    const auto stamp = part_stamp(cdr);
    if (!stamp || i >= parts_.size()) {
        ++malformed_;
        return std::nullopt;
    }
    uint32_t mask = 0;
    const bool is_meta = i + 1 == parts_.size();
    if (is_meta) {
        auto m = decode_meta(cdr);
        if (!m) {
            ++malformed_;
            return std::nullopt;
        }
        mask = m->parts_mask;
    }
    auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Pending& p) { return p.stamp == *stamp; });
    if (it != pending_.end() && it->parts[i]) {  // a second frame with this stamp: the first lost a part
        ++incomplete_;
        pending_.erase(it);
        it = pending_.end();
    }
    if (it == pending_.end()) {
        if (pending_.size() >= max_pending_) {
            pending_.pop_front();
            ++incomplete_;
        }
        pending_.push_back({*stamp, std::vector<std::optional<Bytes>>(parts_.size()), 0, false});
        it = std::prev(pending_.end());
    }
    it->parts[i] = std::move(cdr);
    if (is_meta) {
        it->mask = mask;
        it->have_meta = true;
    }
    if (!complete(*it)) return std::nullopt;
    std::vector<Bytes> out(parts_.size());
    for (size_t k = 0; k < parts_.size(); ++k)
        if (it->parts[k]) out[k] = std::move(*it->parts[k]);
    const size_t older = static_cast<size_t>(it - pending_.begin());
    incomplete_ += older;  // frames that started before this one and are still missing parts
    pending_.erase(pending_.begin(), it + 1);
    return out;
}

}  // namespace holo::dds_bridge
