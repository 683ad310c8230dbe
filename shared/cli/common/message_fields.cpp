#include "shared/cli/common/message_fields.hpp"

#include <fmt/format.h>

#include <cstring>
#include <type_traits>

#include "msgs/all.hpp"

namespace holo::cli {

namespace {

using namespace holo::msgs;

/// Lines of "key: value" at an indentation.
class Yaml {
public:
    template <typename T>
    void field(std::string_view key, const T& v) {
        out_ += fmt::format("{:{}}{}: {}\n", "", indent_, key, v);
    }
    void text(std::string_view key, const char* chars, size_t n) {
        std::string s(chars, strnlen(chars, n));
        out_ += fmt::format("{:{}}{}: '{}'\n", "", indent_, key, s);
    }
    void open(std::string_view key) {
        out_ += fmt::format("{:{}}{}:\n", "", indent_, key);
        indent_ += 2;
    }
    void close() { indent_ -= 2; }
    template <typename T>
    void list(std::string_view key, const T* v, size_t n) {
        std::string s = "[";
        for (size_t i = 0; i < n; ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
        field(key, s + "]");
    }
    std::string str() && { return std::move(out_); }

private:
    std::string out_;
    int indent_ = 0;
};

void header(Yaml& y, const Header& h) {
    y.open("header");
    y.field("seq", h.seq);
    y.field("stamp_ns", h.stamp_ns);
    y.text("frame_id", h.frame_id, sizeof(h.frame_id));
    y.close();
}

void plane(Yaml& y, std::string_view key, const Plane& p, size_t size) {
    y.open(key);
    y.field("width", p.width);
    y.field("height", p.height);
    y.field("step", p.step);
    y.field("encoding", encoding_name(p.encoding));
    y.field("offset", p.offset);
    if (p.offset == 0)
        y.field("data", "<absent>");
    else if (!plane_fits(p, size))
        y.field("data", "<outside the message>");
    else
        y.field("data", fmt::format("<{}x{} {}, {} bytes>", p.width, p.height,
                                    encoding_name(p.encoding), uint64_t{p.step} * p.height));
    y.close();
}

void camera_info(Yaml& y, std::string_view key, const CameraInfo& c) {
    y.open(key);
    y.text("camera_id", c.camera_id, sizeof(c.camera_id));
    y.field("width", c.width);
    y.field("height", c.height);
    y.field("fx", c.fx);
    y.field("fy", c.fy);
    y.field("cx", c.cx);
    y.field("cy", c.cy);
    y.list("distortion", c.distortion, 5);
    y.list("world_from_camera", c.world_from_camera, 16);
    y.field("min_depth_m", c.min_depth_m);
    y.field("max_depth_m", c.max_depth_m);
    y.close();
}

using Bytes = std::span<const std::byte>;

template <typename M>
M load(Bytes d) {
    M m;
    std::memcpy(&m, d.data(), sizeof(M));
    return m;
}

// A camera frame's leading fields: header, intrinsics, colour and depth, and the mask where the
// type has one.
template <typename M>
void camera_frame(Yaml& y, const M& m, Bytes d) {
    header(y, m.header);
    camera_info(y, "info", m.info);
    plane(y, "color", m.color, d.size());
    plane(y, "depth", m.depth, d.size());
    if constexpr (requires { m.mask; }) plane(y, "mask", m.mask, d.size());
}

// One overload per type of msgs::AllMessages: its fields after the fixed struct was read.
void fields(Yaml& y, const Blob& b, Bytes d) {
    header(y, b.header);
    y.field("size", b.size);
    y.field("checksum", fmt::format("'{:016x}'", b.checksum));
    y.field("payload_offset", b.payload_offset);
    const bool in = b.payload_offset >= sizeof(Blob) && b.payload_offset <= d.size() &&
                    b.size <= d.size() - b.payload_offset;
    if (!in) {
        y.field("payload", "<outside the message>");
        return;
    }
    const bool good = fnv1a({reinterpret_cast<const char*>(d.data() + b.payload_offset),
                             static_cast<size_t>(b.size)}) == b.checksum;
    y.field("payload", fmt::format("<{} bytes, checksum {}>", b.size, good ? "ok" : "BAD"));
}

void fields(Yaml& y, const PointCloud& m, Bytes d) {
    header(y, m.header);
    y.open("cameras");
    for (int k = 0; k < 4; ++k) {
        if (m.cameras[k].width == 0) {
            y.field(fmt::format("'{}'", k), "<absent>");
            continue;
        }
        camera_info(y, fmt::format("'{}'", k), m.cameras[k]);
    }
    y.close();
    std::string seqs = "[";
    for (int k = 0; k < 4; ++k)
        seqs += (k ? ", " : "") + (m.source_seq[k] == UINT64_MAX ? std::string("missing")
                                                                 : std::to_string(m.source_seq[k]));
    y.field("source_seq", seqs + "]");
    y.field("count", m.count);
    y.field("camera_mask", fmt::format("0x{:x}", m.camera_mask));
    y.list("bounds_min", m.bounds_min, 3);
    y.list("bounds_max", m.bounds_max, 3);
    y.field("points_offset", m.points_offset);
    const bool in = m.points_offset >= sizeof(PointCloud) && m.points_offset <= d.size() &&
                    uint64_t{m.count} * sizeof(CloudPoint) <= d.size() - m.points_offset;
    y.field("points", in ? fmt::format("<{} points, {} bytes>", m.count,
                                       uint64_t{m.count} * sizeof(CloudPoint))
                         : std::string("<outside the message>"));
}

void fields(Yaml& y, const NodeTiming& t, Bytes) {
    header(y, t.header);
    y.text("node", t.node, sizeof(t.node));
    y.field("step_count", t.step_count);
    y.open("steps");
    for (uint32_t k = 0; k < std::min<uint32_t>(t.step_count, NodeTiming::kMaxSteps); ++k) {
        std::string name(t.step_name[k], strnlen(t.step_name[k], sizeof(t.step_name[k])));
        y.field(name.empty() ? fmt::format("'{}'", k) : name, fmt::format("{:.3f}", t.step_ms[k]));
    }
    y.close();
    y.field("total_ms", fmt::format("{:.3f}", t.total_ms));
}

void fields(Yaml& y, const RgbdFrame& m, Bytes d) {
    camera_frame(y, m, d);
    y.field("camera_index", m.camera_index);
    y.field("flags", fmt::format("0x{:x}{}{}", m.flags, m.flags & kFlagBackground ? " background" : "",
                                 m.flags & kFlagRestart ? " restart" : ""));
}

void fields(Yaml& y, const MaskFrame& m, Bytes d) {
    camera_frame(y, m, d);
    y.field("camera_index", m.camera_index);
    y.field("flags", fmt::format("0x{:x}", m.flags));
    y.field("foreground_pixels", m.foreground_pixels);
}

void fields(Yaml& y, const ForegroundFrame& m, Bytes d) {
    camera_frame(y, m, d);
    plane(y, "confidence", m.confidence, d.size());
    y.field("camera_index", m.camera_index);
    y.field("flags", fmt::format("0x{:x}", m.flags));
    y.field("method", m.method);
}

void fields(Yaml& y, const FlowFrame& m, Bytes d) {
    header(y, m.header);
    plane(y, "flow", m.flow, d.size());
    y.field("camera_index", m.camera_index);
}

void fields(Yaml& y, const HdrViews& m, Bytes d) {
    header(y, m.header);
    y.open("views");
    for (int k = 0; k < kViewCount; ++k) plane(y, fmt::format("'{}'", k), m.views[k], d.size());
    y.close();
    y.open("coverage");
    for (int k = 0; k < kViewCount; ++k) plane(y, fmt::format("'{}'", k), m.coverage[k], d.size());
    y.close();
    y.open("eye_world");
    for (int k = 0; k < kViewCount; ++k) y.list(fmt::format("'{}'", k), m.eye_world[k], 3);
    y.close();
    y.field("method", m.method);
    y.field("source_seq", m.source_seq);
}

void fields(Yaml& y, const DisplayFrame& m, Bytes d) {
    header(y, m.header);
    plane(y, "image", m.image, d.size());
    y.field("layout", m.layout == 0   ? "cross"
                      : m.layout == 1 ? "four_monitors"
                                      : std::to_string(m.layout));
    y.field("stale_mask", fmt::format("0x{:x}", m.stale_mask));
}

void fields(Yaml& y, const EyePosition& m, Bytes) {
    header(y, m.header);
    y.list("position_world", m.position_world, 3);
    y.field("confidence", m.confidence);
    y.field("view_index", m.view_index);
    y.field("tracking", m.tracking);
}

std::string too_short(std::string_view type, Bytes d, size_t need) {
    return fmt::format("<{} bytes: shorter than a {} ({} bytes)>\n", d.size(), type, need);
}

}  // namespace

std::string message_fields(std::string_view type, Bytes d) {
    Yaml y;
    std::string short_by;
    const bool known = msgs::visit_message_type(type, [&]<typename M>() {
        if (d.size() < sizeof(M))
            short_by = too_short(type, d, sizeof(M));
        else
            fields(y, load<M>(d), d);
    });
    if (!short_by.empty()) return short_by;
    if (!known) {
        if (d.size() < sizeof(Header)) return too_short(type, d, sizeof(Header));
        header(y, load<Header>(d));
        y.field("fields", fmt::format("<a {}: not a type in msgs/; {} bytes>", type, d.size()));
    }
    return std::move(y).str();
}

}  // namespace holo::cli
