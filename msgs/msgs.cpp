#include "msgs/camera.hpp"
#include "msgs/foreground.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/render.hpp"

namespace holo::msgs {

std::string_view encoding_name(Encoding e) {
    switch (e) {
        case Encoding::kRgb8: return "rgb8";
        case Encoding::kMono8: return "mono8";
        case Encoding::kDepth32F: return "32FC1";
        case Encoding::kFlow32F: return "32FC2";
        case Encoding::kRgb32F: return "32FC3";
        case Encoding::kMono32F: return "32FC1";
        case Encoding::kRgba8: return "rgba8";
        case Encoding::kNone: return "none";
    }
    return "none";
}

namespace {
Plane plane(uint32_t w, uint32_t h, Encoding e) { return Plane{w, h, 0, e, 0}; }
}  // namespace

size_t rgbd_frame_size(uint32_t width, uint32_t height, RgbdFrame* m) {
    RgbdFrame tmp{};
    RgbdFrame& f = m ? *m : tmp;
    f.color = plane(width, height, Encoding::kRgb8);
    f.depth = plane(width, height, Encoding::kDepth32F);
    Plane* ps[] = {&f.color, &f.depth};
    return layout_planes<RgbdFrame>(ps);
}

size_t mask_frame_size(uint32_t width, uint32_t height, MaskFrame* m) {
    MaskFrame tmp{};
    MaskFrame& f = m ? *m : tmp;
    f.color = plane(width, height, Encoding::kRgb8);
    f.depth = plane(width, height, Encoding::kDepth32F);
    f.mask = plane(width, height, Encoding::kMono8);
    Plane* ps[] = {&f.color, &f.depth, &f.mask};
    return layout_planes<MaskFrame>(ps);
}

size_t foreground_frame_size(uint32_t width, uint32_t height, ForegroundFrame* m) {
    ForegroundFrame tmp{};
    ForegroundFrame& f = m ? *m : tmp;
    f.color = plane(width, height, Encoding::kRgb8);
    f.depth = plane(width, height, Encoding::kDepth32F);
    f.mask = plane(width, height, Encoding::kMono8);
    f.confidence = plane(width, height, Encoding::kMono32F);
    Plane* ps[] = {&f.color, &f.depth, &f.mask, &f.confidence};
    return layout_planes<ForegroundFrame>(ps);
}

size_t point_cloud_size(uint32_t count) {
    size_t at = (sizeof(PointCloud) + 63) & ~size_t{63};
    return at + size_t{count} * sizeof(CloudPoint);
}

size_t hdr_views_size(uint32_t width, uint32_t height, HdrViews* m) {
    HdrViews tmp{};
    HdrViews& f = m ? *m : tmp;
    Plane* ps[2 * kViewCount];
    for (int k = 0; k < kViewCount; ++k) {
        f.views[k] = plane(width, height, Encoding::kRgb32F);
        f.coverage[k] = plane(width, height, Encoding::kMono8);
        ps[k] = &f.views[k];
        ps[kViewCount + k] = &f.coverage[k];
    }
    return layout_planes<HdrViews>(ps);
}

}  // namespace holo::msgs
