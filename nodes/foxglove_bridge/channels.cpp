#include "nodes/foxglove_bridge/channels.hpp"

#include <array>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "msgs/render.hpp"
#include "shared/bag/cdr.hpp"

namespace holo::foxglove {

const std::string_view kNodeTimingName = "holo_msgs/msg/NodeTiming";
const std::string_view kNodeTimingDef =
    "std_msgs/Header header\n"
    "string node\n"
    "string[] step_names\n"
    "float64[] step_ms\n"
    "float64 total_ms\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n";

namespace {

bool is_timing(const bag::SlotType& t) { return t == bag::slot_type_of<msgs::NodeTiming>(); }

std::string_view cstr(const char* s, size_t n) { return {s, strnlen(s, n)}; }

Result<void> encode_timing(ByteSpan slot, Bytes& out) {
    msgs::NodeTiming m;
    if (slot.size() < sizeof m) return make_error("NodeTiming of {} bytes, shorter than its {}-byte struct", slot.size(), sizeof m);
    std::memcpy(&m, slot.data(), sizeof m);
    if (m.step_count > msgs::NodeTiming::kMaxSteps)
        return make_error("NodeTiming with {} steps (at most {})", m.step_count, msgs::NodeTiming::kMaxSteps);
    out.clear();
    bag::cdr::Writer w(out);
    const auto stamp = bag::ros2::to_stamp(m.header.stamp_ns);
    w.i32(stamp.sec);
    w.u32(stamp.nanosec);
    w.str(cstr(m.header.frame_id, sizeof m.header.frame_id));
    w.str(cstr(m.node, sizeof m.node));
    w.u32(m.step_count);
    for (uint32_t i = 0; i < m.step_count; ++i) w.str(cstr(m.step_name[i], sizeof m.step_name[i]));
    w.u32(m.step_count);
    for (uint32_t i = 0; i < m.step_count; ++i) w.f64(m.step_ms[i]);
    w.f64(m.total_ms);
    return {};
}

bool is_views(const bag::SlotType& t) { return t == bag::slot_type_of<msgs::HdrViews>(); }

/// Linear radiance to 8-bit display values: gamma 1/2.2 of x in [0, 1], by x * 4096 (4097 entries).
const std::array<uint8_t, 4097>& gamma_table() {
    static const auto table = [] {
        std::array<uint8_t, 4097> t{};
        for (size_t i = 0; i < t.size(); ++i)
            t[i] = static_cast<uint8_t>(std::lround(255.0 * std::pow(double(i) / 4096.0, 1.0 / 2.2)));
        return t;
    }();
    return table;
}

/// One row: exposure, clamp to [0, 1] (NaN and negatives to 0), the gamma table. The index pass
/// vectorises; the table look-ups are a second pass.
void tonemap_row(const float* src, size_t n, float exposure, const uint8_t* lut, int32_t* idx, uint8_t* dst) {
    const float scale = exposure * 4096.0f;
    for (size_t i = 0; i < n; ++i) {
        float y = src[i] * scale;
        y = y > 0.0f ? y : 0.0f;  // NaN compares false: 0
        y = y < 4096.0f ? y : 4096.0f;
        idx[i] = static_cast<int32_t>(y);
    }
    for (size_t i = 0; i < n; ++i) dst[i] = lut[idx[i]];
}

/// A plane inside a slot of `size` bytes, its rows at least width pixels of `bpp` bytes (no overflow).
bool fits(const msgs::Plane& p, size_t bpp, size_t size) {
    if (p.offset == 0 || p.offset > size || p.step < uint64_t{p.width} * bpp) return false;
    return uint64_t{p.step} * p.height <= size - p.offset;
}

/// View k of a HdrViews slot as an rgb8 sensor_msgs/Image; false when the plane does not fit.
bool encode_preview(const msgs::HdrViews& m, int k, ByteSpan slot, float exposure, std::vector<uint8_t>& rgb,
                    Bytes& out) {
    const msgs::Plane& src = m.views[k];
    out.clear();
    if (src.offset == 0) return true;  // absent
    if (src.encoding != msgs::Encoding::kRgb32F || !fits(src, 12, slot.size())) return false;
    constexpr size_t kAt = 64;  // the preview plane's offset in its scratch "slot" (0 means absent)
    rgb.assign(kAt + size_t{src.width} * 3 * src.height, 0);
    const uint8_t* lut = gamma_table().data();
    thread_local std::vector<float> row;  // the slot's rows need not be float-aligned (bag chunks)
    thread_local std::vector<int32_t> idx;
    row.resize(size_t{src.width} * 3);
    idx.resize(row.size());
    for (uint32_t v = 0; v < src.height; ++v) {
        std::memcpy(row.data(), slot.data() + src.offset + size_t{v} * src.step, row.size() * 4);
        tonemap_row(row.data(), row.size(), exposure, lut, idx.data(), rgb.data() + kAt + size_t{v} * src.width * 3);
    }
    const msgs::Plane p{src.width, src.height, src.width * 3, msgs::Encoding::kRgb8, kAt};
    return bag::ros2::encode_image(m.header, p, rgb, out);
}

}  // namespace

std::vector<ChannelSpec> channels_of(const bag::SlotType& t, std::string_view ring_topic,
                                     const PreviewOptions& preview) {
    const std::string base = "/" + std::string(ring_topic);
    if (is_timing(t)) return {ChannelSpec{base, std::string(kNodeTimingName), std::string(kNodeTimingDef)}};
    std::vector<ChannelSpec> out;
    for (const bag::MirrorPart& p : bag::mirror_parts(t))
        out.push_back({base + std::string(p.suffix), std::string(p.type->name), std::string(p.type->definition)});
    if (is_views(t) && preview.enabled)
        for (int k = 0; k < msgs::kViewCount; ++k)
            out.push_back({fmt::format("{}/view{}_rgb8", base, k), std::string(bag::ros2::kImage.name),
                           std::string(bag::ros2::kImage.definition)});
    return out;
}

Result<void> encode(const bag::SlotType& t, ByteSpan slot, std::vector<Bytes>& out, const PreviewOptions& preview,
                    uint64_t wanted) {
    if (is_timing(t)) {
        out.resize(1);
        return encode_timing(slot, out[0]);
    }
    const size_t mirrored = bag::mirror_parts(t).size();
    const bool previews = is_views(t) && preview.enabled;
    const uint64_t mirrored_bits = mirrored >= 64 ? ~uint64_t{0} : (uint64_t{1} << mirrored) - 1;
    if (previews && !(wanted & mirrored_bits)) {
        // Only previews wanted: skip the ROS copies of all eight planes (13.6 MB at 4 x 512^2),
        // checking here what mirror would have checked.
        if (slot.size() < sizeof(msgs::HdrViews))
            return make_error("a {} of {} bytes, shorter than its struct", t.name, slot.size());
        msgs::HdrViews m;
        std::memcpy(&m, slot.data(), sizeof m);
        out.assign(mirrored, Bytes{});
    } else if (!bag::mirror(t, slot, out)) {
        return make_error("a {} of {} bytes that does not convert (shorter than its struct, or a plane or "
                          "point array outside the slot)", t.name, slot.size());
    }
    if (previews) {
        const size_t first = out.size();
        out.resize(first + msgs::kViewCount);
        msgs::HdrViews m;
        std::memcpy(&m, slot.data(), sizeof m);  // the size and the planes are checked above
        thread_local std::vector<uint8_t> scratch;
        for (int k = 0; k < msgs::kViewCount; ++k)
            if ((first + k >= 64 || ((wanted >> (first + k)) & 1)) &&
                !encode_preview(m, k, slot, preview.exposure, scratch, out[first + k]))
                return make_error("a {} of {} bytes whose view {} is not 32FC3 inside the slot", t.name, slot.size(), k);
    }
    return {};
}

}  // namespace holo::foxglove
