#include "shared/synth/rgbd_pack.hpp"

#include <cstring>

#include "shared/core/check.hpp"

namespace holo::synth {

size_t pack_rgbd_frame(std::span<std::byte> slot, const msgs::CameraInfo& info, const cv::Mat& rgb8,
                       const cv::Mat& depth, uint64_t seq, int64_t stamp_ns, uint32_t camera_index, uint32_t flags) {
    const auto w = static_cast<uint32_t>(rgb8.cols), h = static_cast<uint32_t>(rgb8.rows);
    HOLO_CHECK(rgb8.type() == CV_8UC3 && depth.type() == CV_32FC1 && depth.cols == rgb8.cols && depth.rows == rgb8.rows,
               "pack_rgbd_frame: rgb8 %dx%d type %d, depth %dx%d type %d", rgb8.cols, rgb8.rows, rgb8.type(),
               depth.cols, depth.rows, depth.type());
    msgs::RgbdFrame f{};
    size_t bytes = msgs::rgbd_frame_size(w, h, &f);
    HOLO_CHECK(slot.size() >= bytes, "pack_rgbd_frame: slot of %zu bytes, frame needs %zu", slot.size(), bytes);
    f.header.seq = seq;
    f.header.stamp_ns = stamp_ns;
    msgs::set_frame_id(f.header, info.camera_id);
    f.info = info;
    f.camera_index = camera_index;
    f.flags = flags;
    std::memcpy(slot.data(), &f, sizeof(f));
    void* base = slot.data();
    // Planes already in the slot (a driver that read them there) are left where they are.
    for (uint32_t v = 0; v < h; ++v) {
        uint8_t* c = msgs::plane_row<uint8_t>(base, f.color, v);
        float* d = msgs::plane_row<float>(base, f.depth, v);
        if (c != rgb8.ptr<uint8_t>(v)) std::memcpy(c, rgb8.ptr<uint8_t>(v), size_t{w} * 3);
        if (d != depth.ptr<float>(v)) std::memcpy(d, depth.ptr<float>(v), size_t{w} * 4);
    }
    return bytes;
}

Result<void> unpack_rgbd_frame(const void* message, size_t size, cv::Mat& rgb8, cv::Mat& depth) {
    if (size < sizeof(msgs::RgbdFrame)) return make_error("RgbdFrame: {} bytes is smaller than the header", size);
    msgs::RgbdFrame f;
    std::memcpy(&f, message, sizeof(f));
    if (!msgs::plane_fits(f.color, size) || !msgs::plane_fits(f.depth, size) || f.color.offset == 0 ||
        f.depth.offset == 0 || f.color.encoding != msgs::Encoding::kRgb8 ||
        f.depth.encoding != msgs::Encoding::kDepth32F || f.color.width != f.depth.width ||
        f.color.height != f.depth.height)
        return make_error("RgbdFrame: planes do not fit the {} byte message or have wrong encodings", size);
    rgb8.create(static_cast<int>(f.color.height), static_cast<int>(f.color.width), CV_8UC3);
    depth.create(static_cast<int>(f.depth.height), static_cast<int>(f.depth.width), CV_32FC1);
    for (uint32_t v = 0; v < f.color.height; ++v) {
        std::memcpy(rgb8.ptr<uint8_t>(v), msgs::plane_row<uint8_t>(message, f.color, v), size_t{f.color.width} * 3);
        std::memcpy(depth.ptr<float>(v), msgs::plane_row<float>(message, f.depth, v), size_t{f.depth.width} * 4);
    }
    return ok();
}

}  // namespace holo::synth
