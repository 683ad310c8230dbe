#include "shared/bag/bag.hpp"

#include <fstream>
#include <iterator>

#include "shared/core/check.hpp"

namespace holo::bag {

Result<std::unique_ptr<BagWriter>> BagWriter::create(const std::string& path, Options options) {
    // Not "ros2": that profile says every channel is cdr/ros2msg, and the raw channels are not.
    // The mirror channels follow the ros2 profile's channel rules (docs/bag_format.md).
    options.mcap.profile = std::string(kProfile);
    auto w = mcap::Writer::create(path, options.mcap);
    if (!w) return w.error();
    auto b = std::unique_ptr<BagWriter>(new BagWriter);
    b->w_ = std::move(w.value());
    b->opt_ = std::move(options);
    return b;
}

Result<uint16_t> BagWriter::schema_for(std::string_view name, std::string_view encoding,
                                       std::string_view data) {
    std::string key = std::string(encoding) + "\n" + std::string(name);
    if (auto it = schema_ids_.find(key); it != schema_ids_.end()) return it->second;
    mcap::Schema s;
    s.name = std::string(name);
    s.encoding = std::string(encoding);
    s.data.assign(data.begin(), data.end());
    auto id = w_->add_schema(std::move(s));
    if (!id) return id.error();
    schema_ids_[key] = id.value();
    return id.value();
}

Result<size_t> BagWriter::add_topic(const std::string& topic, const SlotType& type,
                                    uint64_t slot_bytes) {
    Topic t;
    t.name = topic;
    t.type = type;
    std::string root = topic.starts_with('/') ? topic : "/" + topic;
    std::string desc = fmt::format(
        "A holo ring slot, byte for byte: the fixed struct of {} (version {}, layout hash "
        "0x{:016x}) followed by its planes; see msgs/ in the HoloPyramid sources.\n",
        type.name, type.version, type.hash);
    auto sid = schema_for(type.name, kSlotEncoding, desc);
    if (!sid) return sid.error();
    mcap::Channel raw;
    raw.schema_id = sid.value();
    raw.topic = root;
    raw.message_encoding = std::string(kSlotEncoding);
    raw.metadata = {{std::string(kKeyTopic), topic},
                    {std::string(kKeyType), type.name},
                    {std::string(kKeyVersion), std::to_string(type.version)},
                    {std::string(kKeyHash), fmt::format("0x{:016x}", type.hash)},
                    {std::string(kKeySlotBytes), std::to_string(slot_bytes)}};
    auto cid = w_->add_channel(std::move(raw));
    if (!cid) return cid.error();
    t.raw_channel = cid.value();
    if (opt_.ros_mirror) {
        for (const MirrorPart& p : mirror_parts(type)) {
            auto s = schema_for(p.type->name, "ros2msg", p.type->definition);
            if (!s) return s.error();
            mcap::Channel c;
            c.schema_id = s.value();
            c.topic = root + std::string(p.suffix);
            c.message_encoding = "cdr";
            // The ros2 profile requires offered_qos_profiles; empty means "defaults" to rosbag2.
            c.metadata = {{std::string(kKeySource), topic}, {"offered_qos_profiles", ""}};
            auto id = w_->add_channel(std::move(c));
            if (!id) return id.error();
            t.ros_channels.push_back(id.value());
        }
    }
    topics_.push_back(std::move(t));
    return topics_.size() - 1;
}

Result<void> BagWriter::write_slot(size_t topic, uint64_t log_time_ns, mcap::ByteSpan slot) {
    HOLO_CHECK(topic < topics_.size(), "topic handle %zu of %zu", topic, topics_.size());
    Topic& t = topics_[topic];
    mcap::MessageView m;
    m.channel_id = t.raw_channel;
    m.log_time = log_time_ns;
    m.publish_time = log_time_ns;
    if (slot.size() >= sizeof(msgs::Header)) {
        msgs::Header h;
        std::memcpy(&h, slot.data(), sizeof h);
        m.sequence = static_cast<uint32_t>(h.seq);
        if (h.stamp_ns >= 0) m.publish_time = static_cast<uint64_t>(h.stamp_ns);
    }
    m.data = slot;
    if (auto r = w_->write(m); !r) return r;
    ++t.stats.slots;
    t.stats.bytes += slot.size();
    if (t.ros_channels.empty()) return ok();
    if (!mirror(t.type, slot, parts_)) {
        ++t.stats.malformed;
        return ok();
    }
    for (size_t i = 0; i < parts_.size(); ++i) {
        if (parts_[i].empty()) continue;
        m.channel_id = t.ros_channels[i];
        m.data = parts_[i];
        if (auto r = w_->write(m); !r) return r;
    }
    return ok();
}

Result<void> BagWriter::attach(const std::string& name, const std::string& content_type,
                               mcap::Bytes data) {
    mcap::Attachment a;
    a.name = name;
    a.content_type = content_type;
    a.data = std::move(data);
    return w_->attach(a);
}

Result<void> BagWriter::attach_file(const std::string& path, const std::string& name) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return make_error("bag: cannot read attachment '{}'", path);
    mcap::Bytes data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::string type = "application/octet-stream";
    if (path.ends_with(".yaml") || path.ends_with(".yml")) type = "application/yaml";
    else if (path.ends_with(".json")) type = "application/json";
    else if (path.ends_with(".txt")) type = "text/plain";
    return attach(name.empty() ? path : name, type, std::move(data));
}

Result<void> BagWriter::add_metadata(const std::string& name, mcap::StringMap values) {
    return w_->add_metadata(mcap::Metadata{name, std::move(values)});
}

Result<void> BagWriter::close() { return w_->close(); }

namespace {
std::string meta(const mcap::Channel& c, std::string_view key) {
    auto it = c.metadata.find(std::string(key));
    return it == c.metadata.end() ? std::string() : it->second;
}
}  // namespace

std::optional<SlotType> slot_type(const mcap::Channel& c) {
    if (c.message_encoding != kSlotEncoding) return std::nullopt;
    SlotType t;
    t.name = meta(c, kKeyType);
    t.version = static_cast<uint32_t>(std::strtoul(meta(c, kKeyVersion).c_str(), nullptr, 10));
    t.hash = std::strtoull(meta(c, kKeyHash).c_str(), nullptr, 16);
    if (t.name.empty()) return std::nullopt;
    return t;
}

std::string slot_topic(const mcap::Channel& c) {
    std::string t = meta(c, kKeyTopic);
    return t.empty() ? c.topic : t;
}

uint64_t slot_bytes(const mcap::Channel& c) {
    return std::strtoull(meta(c, kKeySlotBytes).c_str(), nullptr, 10);
}

Result<void> read_slots(mcap::Reader& r, const std::function<bool(const SlotMessage&)>& fn,
                        uint64_t start_time) {
    // Channel -> (type, topic) resolved once, not per message.
    std::map<uint16_t, std::pair<SlotType, std::string>> known;
    return r.read_messages(
        [&](const mcap::Channel& c, const mcap::MessageView& m) {
            auto it = known.find(c.id);
            if (it == known.end()) {
                auto t = slot_type(c);
                if (!t) return true;
                it = known.emplace(c.id, std::make_pair(*t, slot_topic(c))).first;
            }
            SlotMessage s{&c, it->second.first, it->second.second, m.log_time, m.publish_time,
                          m.sequence, m.data};
            return fn(s);
        },
        start_time);
}

}  // namespace holo::bag
