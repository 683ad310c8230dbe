#include "shared/bag/ros_mirror.hpp"

#include "msgs/foreground.hpp"
#include "msgs/render.hpp"

namespace holo::bag {

namespace {

using ros2::kCameraInfo;
using ros2::kImage;
using ros2::kPointCloud2;

constexpr MirrorPart kRgbdParts[] = {
    {"/color", &kImage}, {"/depth", &kImage}, {"/camera_info", &kCameraInfo}};
constexpr MirrorPart kMaskParts[] = {
    {"/color", &kImage}, {"/depth", &kImage}, {"/mask", &kImage}, {"/camera_info", &kCameraInfo}};
constexpr MirrorPart kForegroundParts[] = {{"/color", &kImage},      {"/depth", &kImage},
                                           {"/mask", &kImage},       {"/confidence", &kImage},
                                           {"/camera_info", &kCameraInfo}};
constexpr MirrorPart kFlowParts[] = {{"/flow", &kImage}};
constexpr MirrorPart kHdrParts[] = {
    {"/view0", &kImage},     {"/view1", &kImage},     {"/view2", &kImage},
    {"/view3", &kImage},     {"/coverage0", &kImage}, {"/coverage1", &kImage},
    {"/coverage2", &kImage}, {"/coverage3", &kImage}};
constexpr MirrorPart kDisplayParts[] = {{"/image", &kImage}};
constexpr MirrorPart kCloudParts[] = {{"/points", &kPointCloud2}};

template <typename M>
bool matches(const SlotType& t) {
    return t.name == M::kTypeName && t.version == M::kVersion && t.hash == msgs::type_hash<M>();
}

/// The fixed struct, copied out: slot bytes from a bag chunk need not be aligned.
template <typename M>
bool load(mcap::ByteSpan slot, M& m) {
    if (slot.size() < sizeof(M)) return false;
    std::memcpy(&m, slot.data(), sizeof(M));
    return true;
}

/// Encodes planes[i] into out[i]; a plane that is present but does not fit fails the slot.
bool images(const msgs::Header& h, std::initializer_list<const msgs::Plane*> planes,
            mcap::ByteSpan slot, std::vector<mcap::Bytes>& out) {
    size_t i = 0;
    for (const msgs::Plane* p : planes) {
        out[i].clear();
        if (p->offset != 0 && !ros2::encode_image(h, *p, slot, out[i])) return false;
        ++i;
    }
    return true;
}

}  // namespace

std::span<const MirrorPart> mirror_parts(const SlotType& t) {
    if (matches<msgs::RgbdFrame>(t)) return kRgbdParts;
    if (matches<msgs::MaskFrame>(t)) return kMaskParts;
    if (matches<msgs::ForegroundFrame>(t)) return kForegroundParts;
    if (matches<msgs::FlowFrame>(t)) return kFlowParts;
    if (matches<msgs::HdrViews>(t)) return kHdrParts;
    if (matches<msgs::DisplayFrame>(t)) return kDisplayParts;
    if (matches<msgs::PointCloud>(t)) return kCloudParts;
    return {};
}

bool mirror(const SlotType& t, mcap::ByteSpan slot, std::vector<mcap::Bytes>& out) {
    out.resize(mirror_parts(t).size());
    if (matches<msgs::RgbdFrame>(t)) {
        msgs::RgbdFrame m;
        if (!load(slot, m) || !images(m.header, {&m.color, &m.depth}, slot, out)) return false;
        ros2::encode_camera_info(m.header, m.info, out[2]);
        return true;
    }
    if (matches<msgs::MaskFrame>(t)) {
        msgs::MaskFrame m;
        if (!load(slot, m) || !images(m.header, {&m.color, &m.depth, &m.mask}, slot, out))
            return false;
        ros2::encode_camera_info(m.header, m.info, out[3]);
        return true;
    }
    if (matches<msgs::ForegroundFrame>(t)) {
        msgs::ForegroundFrame m;
        if (!load(slot, m) ||
            !images(m.header, {&m.color, &m.depth, &m.mask, &m.confidence}, slot, out))
            return false;
        ros2::encode_camera_info(m.header, m.info, out[4]);
        return true;
    }
    if (matches<msgs::FlowFrame>(t)) {
        msgs::FlowFrame m;
        return load(slot, m) && images(m.header, {&m.flow}, slot, out);
    }
    if (matches<msgs::HdrViews>(t)) {
        msgs::HdrViews m;
        if (!load(slot, m)) return false;
        return images(m.header, {&m.views[0], &m.views[1], &m.views[2], &m.views[3],
                                 &m.coverage[0], &m.coverage[1], &m.coverage[2], &m.coverage[3]},
                      slot, out);
    }
    if (matches<msgs::DisplayFrame>(t)) {
        msgs::DisplayFrame m;
        return load(slot, m) && images(m.header, {&m.image}, slot, out);
    }
    if (matches<msgs::PointCloud>(t)) {
        msgs::PointCloud m;
        return load(slot, m) && ros2::encode_point_cloud(m, slot, out[0]);
    }
    return true;
}

}  // namespace holo::bag
