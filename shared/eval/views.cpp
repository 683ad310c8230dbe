#include "shared/eval/views.hpp"

#include <cmath>
#include <limits>

namespace holo::eval {
namespace {

uint64_t fnv_bytes(const uint8_t* p, size_t n, uint64_t h) {
    for (size_t i = 0; i < n; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

uint64_t fnv_mat(const cv::Mat& m, uint64_t h) {
    const size_t row_bytes = size_t(m.cols) * m.elemSize();
    uint64_t dims[2] = {uint64_t(m.cols), uint64_t(m.rows)};
    h = fnv_bytes(reinterpret_cast<const uint8_t*>(dims), sizeof(dims), h);
    for (int v = 0; v < m.rows; ++v) h = fnv_bytes(m.ptr<uint8_t>(v), row_bytes, h);
    return h;
}

}  // namespace

Result<ViewSet> views_from_message(const void* base, size_t size) {
    if (size < sizeof(msgs::HdrViews))
        return make_error("HdrViews: message of {} bytes is smaller than its header ({})", size,
                          sizeof(msgs::HdrViews));
    msgs::HdrViews m;
    std::memcpy(&m, base, sizeof(m));
    ViewSet out;
    out.seq = m.header.seq;
    out.method = m.method;
    for (int k = 0; k < msgs::kViewCount; ++k) {
        const msgs::Plane& p = m.views[k];
        if (p.offset == 0 || p.encoding != msgs::Encoding::kRgb32F || !msgs::plane_fits(p, size))
            return make_error("HdrViews seq {}: view {} plane is absent, not kRgb32F ({}) or outside "
                              "the {}-byte message",
                              m.header.seq, k, msgs::encoding_name(p.encoding), size);
        cv::Mat view(int(p.height), int(p.width), CV_32FC3);
        for (uint32_t v = 0; v < p.height; ++v)
            std::memcpy(view.ptr<float>(int(v)), msgs::plane_row<float>(base, p, v),
                        size_t(p.width) * 12);
        out.radiance[size_t(k)] = view;
        const msgs::Plane& c = m.coverage[k];
        if (c.offset == 0) continue;
        if (c.encoding != msgs::Encoding::kMono8 || !msgs::plane_fits(c, size) ||
            c.width != p.width || c.height != p.height)
            return make_error("HdrViews seq {}: coverage {} plane is not kMono8 {}x{} or lies outside "
                              "the {}-byte message", m.header.seq, k, p.width, p.height, size);
        cv::Mat cov(int(c.height), int(c.width), CV_8UC1);
        for (uint32_t v = 0; v < c.height; ++v)
            std::memcpy(cov.ptr<uint8_t>(int(v)), msgs::plane_row<uint8_t>(base, c, v), c.width);
        out.coverage[size_t(k)] = cov;
    }
    return out;
}

uint64_t views_digest(const ViewSet& views) {
    uint64_t h = 1469598103934665603ull;
    for (size_t k = 0; k < views.radiance.size(); ++k) {
        h = fnv_mat(views.radiance[k], h);
        h = fnv_mat(views.coverage[k], h);
    }
    return h;
}

double max_abs_difference(const ViewSet& a, const ViewSet& b) {
    double worst = 0.0;
    for (size_t k = 0; k < a.radiance.size(); ++k) {
        const cv::Mat& x = a.radiance[k];
        const cv::Mat& y = b.radiance[k];
        if (x.size() != y.size() || x.type() != y.type()) return std::numeric_limits<double>::infinity();
        if (x.empty()) continue;
        worst = std::max(worst, cv::norm(x, y, cv::NORM_INF));
    }
    return worst;
}

}  // namespace holo::eval
