#include "nodes/foxglove_bridge/channels.hpp"

#include <cstring>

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

}  // namespace

std::vector<ChannelSpec> channels_of(const bag::SlotType& t, std::string_view ring_topic) {
    const std::string base = "/" + std::string(ring_topic);
    if (is_timing(t)) return {ChannelSpec{base, std::string(kNodeTimingName), std::string(kNodeTimingDef)}};
    std::vector<ChannelSpec> out;
    for (const bag::MirrorPart& p : bag::mirror_parts(t))
        out.push_back({base + std::string(p.suffix), std::string(p.type->name), std::string(p.type->definition)});
    return out;
}

Result<void> encode(const bag::SlotType& t, ByteSpan slot, std::vector<Bytes>& out) {
    if (is_timing(t)) {
        out.resize(1);
        return encode_timing(slot, out[0]);
    }
    if (!bag::mirror(t, slot, out))
        return make_error("a {} of {} bytes that does not convert (shorter than its struct, or a plane or "
                          "point array outside the slot)", t.name, slot.size());
    return {};
}

}  // namespace holo::foxglove
