#include "shared/bag/ros2_bag.hpp"

#include <sys/stat.h>
#include <time.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "msgs/foreground.hpp"
#include "msgs/render.hpp"
#include "shared/bag/bag.hpp"
#include "shared/core/check.hpp"

namespace holo::bag {

namespace {

/// rosbag2's offered_qos_profiles: a YAML list of the QoS the publishers offered, which
/// `ros2 bag play` offers again. Reliable; /tf_static transient local (late joiners get the
/// poses, as from a tf2 StaticTransformBroadcaster), the rest volatile. history 3 (unknown) and
/// zero durations (unspecified) are what rosbag2 itself records for what it cannot discover.
std::string qos_yaml(bool transient_local) {
    return fmt::format(
        "- history: 3\n  depth: 0\n  reliability: 1\n  durability: {}\n"
        "  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n"
        "  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n"
        "  avoid_ros_namespace_conventions: false\n",
        transient_local ? 1 : 2);
}

int64_t clock_ns(clockid_t id) {
    struct timespec ts;
    clock_gettime(id, &ts);
    return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

uint64_t shifted(uint64_t t, int64_t offset) {
    const int64_t v = static_cast<int64_t>(t) + offset;
    return v < 0 ? 0 : static_cast<uint64_t>(v);
}

std::string frame_id_of(const msgs::Header& h) {
    return std::string(h.frame_id, strnlen(h.frame_id, sizeof h.frame_id));
}

template <typename M>
bool is(const SlotType& t) {
    return t == slot_type_of<M>();
}

/// The camera's pose in a slot of a type that carries a CameraInfo (false for other types).
bool camera_info_of(const SlotType& t, mcap::ByteSpan slot, msgs::CameraInfo& info) {
    // RgbdFrame, MaskFrame and ForegroundFrame all start with Header, then CameraInfo.
    static_assert(offsetof(msgs::RgbdFrame, info) == sizeof(msgs::Header));
    static_assert(offsetof(msgs::MaskFrame, info) == sizeof(msgs::Header));
    static_assert(offsetof(msgs::ForegroundFrame, info) == sizeof(msgs::Header));
    if (!is<msgs::RgbdFrame>(t) && !is<msgs::MaskFrame>(t) && !is<msgs::ForegroundFrame>(t)) return false;
    if (slot.size() < sizeof(msgs::Header) + sizeof(msgs::CameraInfo)) return false;
    std::memcpy(&info, slot.data() + sizeof(msgs::Header), sizeof info);
    return true;
}

}  // namespace

int64_t realtime_minus_monotonic_ns() {
    // Monotonic read between two wall-clock reads: the offset is good to half their gap.
    const int64_t r0 = clock_ns(CLOCK_REALTIME);
    const int64_t m = clock_ns(CLOCK_MONOTONIC);
    const int64_t r1 = clock_ns(CLOCK_REALTIME);
    return r0 + (r1 - r0) / 2 - m;
}

mcap::StringMap clock_metadata(int64_t offset) {
    return {{std::string(kKeyRealtimeMinusMonotonic), std::to_string(offset)},
            {"monotonic_ns", std::to_string(clock_ns(CLOCK_MONOTONIC))},
            {"realtime_ns", std::to_string(clock_ns(CLOCK_REALTIME))}};
}

Result<std::unique_ptr<Ros2BagWriter>> Ros2BagWriter::create(const std::string& path, Options options) {
    options.mcap.profile = std::string(kRos2Profile);
    auto w = mcap::Writer::create(path, options.mcap);
    if (!w) return w.error();
    auto b = std::unique_ptr<Ros2BagWriter>(new Ros2BagWriter);
    b->w_ = std::move(w.value());
    b->offset_ = options.wall_offset_ns;
    return b;
}

Result<uint16_t> Ros2BagWriter::schema_for(const ros2::MsgType& type) {
    std::string key(type.name);
    if (auto it = schema_ids_.find(key); it != schema_ids_.end()) return it->second;
    mcap::Schema s;
    s.name = key;
    s.encoding = "ros2msg";
    s.data.assign(type.definition.begin(), type.definition.end());
    auto id = w_->add_schema(std::move(s));
    if (!id) return id.error();
    schema_ids_[key] = id.value();
    return id.value();
}

Result<uint16_t> Ros2BagWriter::channel(std::string topic, const ros2::MsgType& type,
                                        bool transient_local, const std::string& source) {
    auto s = schema_for(type);
    if (!s) return s.error();
    mcap::Channel c;
    c.schema_id = s.value();
    c.topic = std::move(topic);
    c.message_encoding = "cdr";
    c.metadata = {{"offered_qos_profiles", qos_yaml(transient_local)}};
    if (!source.empty()) c.metadata[std::string(kKeySource)] = source;
    return w_->add_channel(std::move(c));
}

Result<size_t> Ros2BagWriter::add_topic(const std::string& topic, const SlotType& type) {
    Topic t;
    t.name = topic;
    t.type = type;
    const std::string root = topic.starts_with('/') ? topic : "/" + topic;
    for (const MirrorPart& p : mirror_parts(type)) {
        auto id = channel(root + std::string(p.suffix), *p.type, false, topic);
        if (!id) return id.error();
        t.channels.push_back(id.value());
        t.depth.push_back(p.suffix == "/depth");
    }
    t.camera = is<msgs::RgbdFrame>(type) || is<msgs::MaskFrame>(type) || is<msgs::ForegroundFrame>(type);
    t.eyes = is<msgs::EyePosition>(type) || is<msgs::HdrViews>(type);
    topics_.push_back(std::move(t));
    return topics_.size() - 1;
}

Result<void> Ros2BagWriter::write(uint16_t channel, uint64_t log_time, uint64_t publish_time,
                                  uint32_t seq, mcap::ByteSpan data) {
    mcap::MessageView m;
    m.channel_id = channel;
    m.log_time = log_time;
    m.publish_time = publish_time;
    m.sequence = seq;
    m.data = data;
    return w_->write(m);
}

Result<void> Ros2BagWriter::camera_pose(Topic& t, const msgs::Header& h, const double* wfc,
                                        uint64_t log_time) {
    std::string child = frame_id_of(h);
    if (child.empty()) child = t.name;
    std::array<double, 16> pose;
    std::copy(wfc, wfc + 16, pose.begin());
    if (auto it = poses_.find(child); it != poses_.end() && it->second == pose) return ok();
    poses_[child] = pose;
    ros2::TransformStamped tr;
    if (!ros2::transform_from_matrix(wfc, tr)) {
        ++t.stats.no_pose;
        return ok();
    }
    tr.stamp = ros2::to_stamp(h.stamp_ns + offset_);
    tr.frame_id = "world";
    tr.child_frame_id = child;
    statics_[child] = tr;
    // Every message holds every camera, as a tf2 StaticTransformBroadcaster publishes: the last
    // /tf_static message alone is the whole set.
    std::vector<ros2::TransformStamped> all;
    for (const auto& [name, s] : statics_) all.push_back(s);
    if (!tf_static_) {
        auto id = channel("/tf_static", ros2::kTFMessage, true, "");
        if (!id) return id.error();
        tf_static_ = id.value();
    }
    ros2::encode_tf_message(all, scratch_);
    ++tf_static_count_;
    ++t.stats.messages;
    return write(*tf_static_, log_time, log_time, static_cast<uint32_t>(tf_static_count_), scratch_);
}

Result<void> Ros2BagWriter::eyes(Topic& t, mcap::ByteSpan slot, const msgs::Header& h, uint64_t log_time) {
    std::vector<ros2::TransformStamped> out;
    auto add = [&](const float* p, std::string child) {
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return;
        ros2::TransformStamped tr;
        tr.stamp = ros2::to_stamp(h.stamp_ns + offset_);
        tr.frame_id = "world";
        tr.child_frame_id = std::move(child);
        for (int i = 0; i < 3; ++i) tr.translation[i] = p[i];
        out.push_back(std::move(tr));
    };
    if (is<msgs::EyePosition>(t.type) && slot.size() >= sizeof(msgs::EyePosition)) {
        msgs::EyePosition e;
        std::memcpy(&e, slot.data(), sizeof e);
        add(e.position_world, fmt::format("eye{}", e.view_index));
    } else if (is<msgs::HdrViews>(t.type) && slot.size() >= sizeof(msgs::HdrViews)) {
        msgs::HdrViews v;
        std::memcpy(&v, slot.data(), sizeof v);
        for (int k = 0; k < msgs::kViewCount; ++k) add(v.eye_world[k], fmt::format("view{}_eye", k));
    }
    if (out.empty()) return ok();
    if (!tf_) {
        auto id = channel("/tf", ros2::kTFMessage, false, "");
        if (!id) return id.error();
        tf_ = id.value();
    }
    ros2::encode_tf_message(out, scratch_);
    ++tf_count_;
    ++t.stats.messages;
    return write(*tf_, log_time, shifted(static_cast<uint64_t>(std::max<int64_t>(h.stamp_ns, 0)), offset_),
                 static_cast<uint32_t>(h.seq), scratch_);
}

Result<void> Ros2BagWriter::write_slot(size_t topic, uint64_t log_time_ns, mcap::ByteSpan slot) {
    HOLO_CHECK(topic < topics_.size(), "topic handle %zu of %zu", topic, topics_.size());
    Topic& t = topics_[topic];
    ++t.stats.slots;
    if (t.channels.empty() && !t.eyes) {
        ++t.stats.no_ros_type;
        return ok();
    }
    if (slot.size() < sizeof(msgs::Header)) {
        ++t.stats.malformed;
        return ok();
    }
    msgs::Header h;
    std::memcpy(&h, slot.data(), sizeof h);
    const uint64_t log_time = shifted(log_time_ns, offset_);
    const uint64_t publish_time = h.stamp_ns >= 0 ? shifted(static_cast<uint64_t>(h.stamp_ns), offset_) : log_time;
    const uint32_t seq = static_cast<uint32_t>(h.seq);
    if (!t.channels.empty()) {
        if (!mirror(t.type, slot, parts_)) {
            ++t.stats.malformed;
            return ok();
        }
        for (size_t i = 0; i < parts_.size(); ++i) {
            if (parts_[i].empty()) continue;
            ros2::shift_stamp(parts_[i], offset_);
            if (t.depth[i]) t.stats.nan_pixels += ros2::unknown_depth_to_nan(parts_[i]);
            if (auto r = write(t.channels[i], log_time, publish_time, seq, parts_[i]); !r) return r;
            ++t.stats.messages;
        }
    }
    msgs::CameraInfo info;
    if (t.camera && camera_info_of(t.type, slot, info))
        if (auto r = camera_pose(t, h, info.world_from_camera, log_time); !r) return r;
    if (t.eyes)
        if (auto r = eyes(t, slot, h, log_time); !r) return r;
    return ok();
}

Result<void> Ros2BagWriter::attach(const mcap::Attachment& a) { return w_->attach(a); }

Result<void> Ros2BagWriter::attach_file(const std::string& path, const std::string& name) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return make_error("bag: cannot read attachment '{}'", path);
    mcap::Attachment a;
    a.name = name.empty() ? path : name;
    a.data.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    a.content_type = "application/octet-stream";
    if (path.ends_with(".yaml") || path.ends_with(".yml")) a.content_type = "application/yaml";
    else if (path.ends_with(".json")) a.content_type = "application/json";
    else if (path.ends_with(".txt")) a.content_type = "text/plain";
    return w_->attach(a);
}

Result<void> Ros2BagWriter::add_metadata(const std::string& name, mcap::StringMap values) {
    return w_->add_metadata(mcap::Metadata{name, std::move(values)});
}

Result<void> Ros2BagWriter::close() { return w_->close(); }

namespace {

/// The offset an export uses and where it came from.
std::pair<int64_t, std::string> export_clock(const std::string& in, mcap::Reader& r,
                                             const std::vector<mcap::Metadata>& md) {
    for (const auto& m : md)
        if (m.name == kClockMetadata)
            if (auto it = m.metadata.find(std::string(kKeyRealtimeMinusMonotonic)); it != m.metadata.end())
                return {std::strtoll(it->second.c_str(), nullptr, 10),
                        "recorded (the bag's holo.clock metadata)"};
    struct stat st {};
    ::stat(in.c_str(), &st);
    const int64_t mtime = int64_t{st.st_mtim.tv_sec} * 1000000000 + st.st_mtim.tv_nsec;
    for (const auto& m : md)
        if (m.name == "holo.recording")
            if (auto it = m.metadata.find("end_ns"); it != m.metadata.end())
                return {mtime - std::strtoll(it->second.c_str(), nullptr, 10),
                        "estimated: the file's modification time is taken as the recording's end_ns "
                        "(the bag has no holo.clock metadata)"};
    const uint64_t last = r.summary().statistics ? r.summary().statistics->message_end_time : 0;
    return {mtime - static_cast<int64_t>(last),
            "estimated: the file's modification time is taken as its last log time (the bag has no "
            "holo.clock metadata)"};
}

}  // namespace

Result<ExportReport> export_ros2(const std::string& in, const std::string& out, const ExportOptions& o) {
    auto r = mcap::Reader::open(in);
    if (!r) return r.error();
    if (r->header().profile == kRos2Profile)
        return make_error("{} is already a ros2-profile bag (it has no raw slots to export)", in);
    auto md = r->metadata();
    if (!md) return md.error();
    auto att = r->attachments();
    if (!att) return att.error();

    ExportReport rep;
    if (o.wall_offset_ns) {
        rep.wall_offset_ns = *o.wall_offset_ns;
        rep.clock_source = "given (--wall-offset-ns)";
    } else {
        std::tie(rep.wall_offset_ns, rep.clock_source) = export_clock(in, *r, *md);
    }
    Ros2BagWriter::Options wo;
    wo.mcap.compression = o.compression;
    wo.mcap.chunk_size = o.chunk_size;
    wo.mcap.library = "holo bag export";
    wo.wall_offset_ns = rep.wall_offset_ns;
    auto w = Ros2BagWriter::create(out, wo);
    if (!w) return w.error();
    Ros2BagWriter& b = **w;
    for (const auto& a : *att) {
        if (auto x = b.attach(a); !x) return x.error();
        ++rep.attachments;
    }
    for (const auto& m : *md)
        if (auto x = b.add_metadata(m.name, m.metadata); !x) return x.error();

    // Raw channels in id order, declared up front so the channel list does not depend on which
    // topic's first message comes first.
    std::map<uint16_t, size_t> handle;
    for (const auto& [id, ch] : r->summary().channels) {
        auto t = slot_type(ch);
        if (!t) continue;
        auto h = b.add_topic(slot_topic(ch), *t);
        if (!h) return h.error();
        handle[id] = h.value();
        rep.topics.emplace_back(slot_topic(ch), Ros2TopicStats{});
    }
    Result<void> failed = ok();
    auto rs = read_slots(*r, [&](const SlotMessage& m) {
        auto it = handle.find(m.channel->id);
        if (it == handle.end()) {  // a channel the summary did not list (a summary-less file)
            auto h = b.add_topic(std::string(m.topic), m.type);
            if (!h) {
                failed = h.error();
                return false;
            }
            it = handle.emplace(m.channel->id, h.value()).first;
            rep.topics.emplace_back(std::string(m.topic), Ros2TopicStats{});
        }
        if (auto x = b.write_slot(it->second, m.log_time, m.slot); !x) {
            failed = x;
            return false;
        }
        ++rep.slots;
        return true;
    });
    if (!rs) return rs.error();
    if (!failed) return failed.error();
    for (size_t i = 0; i < rep.topics.size(); ++i) {
        rep.topics[i].second = b.stats(i);
        rep.messages += b.stats(i).messages;
    }
    rep.tf_static = b.tf_static_messages();
    rep.tf = b.tf_messages();
    mcap::StringMap info{{"source", in},
                         {std::string(kKeyRealtimeMinusMonotonic), std::to_string(rep.wall_offset_ns)},
                         {"clock", rep.clock_source}};
    if (auto x = b.add_metadata("holo.export", std::move(info)); !x) return x.error();
    if (auto x = b.close(); !x) return x.error();
    return rep;
}

}  // namespace holo::bag
