#include "nodes/compositor/display_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace holo::compositor {

glm::vec3 tone_map(const glm::vec3& hdr, float exposure, ToneOperator op) {
    glm::vec3 x = glm::max(hdr * exposure, glm::vec3(0.0f));
    switch (op) {
        case ToneOperator::kAces:
            // Narkowicz 2015 fit of the ACES filmic curve.
            x = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
            break;
        case ToneOperator::kReinhard:
            x = x / (glm::vec3(1.0f) + x);
            break;
        case ToneOperator::kClamp:
            break;
    }
    return glm::clamp(x, glm::vec3(0.0f), glm::vec3(1.0f));
}

uint8_t encode_srgb8(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return uint8_t(std::lround(s * 255.0f));
}

IMat2 view_transform(int rotation_deg, bool mirror_x) {
    // Columns are the images of the view's x (right) and y (down) axes on the canvas (x right,
    // y down). Counter-clockwise on screen: right -> up, i.e. (1, 0) -> (0, -1).
    int q = ((rotation_deg / 90) % 4 + 4) % 4;
    IMat2 r(1);
    for (int i = 0; i < q; ++i) r = IMat2(glm::ivec2(0, -1), glm::ivec2(1, 0)) * r;
    IMat2 mir = mirror_x ? IMat2(glm::ivec2(-1, 0), glm::ivec2(0, 1)) : IMat2(1);
    return r * mir;
}

IMat2 glass_transform(int side) {
    static constexpr int kCos[4] = {1, 0, -1, 0};
    static constexpr int kSin[4] = {0, 1, 0, -1};
    glm::ivec2 s(kCos[side & 3], kSin[side & 3]);  // outward, world xy
    glm::ivec2 r(-s.y, s.x);                       // (-s) x z
    // View right (+x) -> r; view down (+y) -> -s. World (wx, wy) -> canvas (wx, -wy).
    return IMat2(glm::ivec2(r.x, -r.y), glm::ivec2(-s.x, s.y));
}

Layout cross_layout(int view_w, int view_h, int canvas_px, int distance_px) {
    Layout l;
    l.view_width = view_w;
    l.view_height = view_h;
    int big = std::max(view_w, view_h);
    l.width = l.height = canvas_px > 0 ? canvas_px : 3 * big;
    int d = distance_px > 0 ? distance_px : big;
    static constexpr int kCos[4] = {1, 0, -1, 0};
    static constexpr int kSin[4] = {0, 1, 0, -1};
    for (int k = 0; k < 4; ++k) {
        l.views[size_t(k)].m = glass_transform(k);
        l.views[size_t(k)].centre_px = glm::ivec2(l.width / 2 + kCos[k] * d, l.height / 2 - kSin[k] * d);
    }
    return l;
}

Layout four_monitor_layout(int view_w, int view_h, const std::array<IMat2, 4>& transforms) {
    Layout l;
    l.view_width = view_w;
    l.view_height = view_h;
    int big = std::max(view_w, view_h);
    l.width = 4 * big;
    l.height = big;
    for (int k = 0; k < 4; ++k) {
        l.views[size_t(k)].m = transforms[size_t(k)];
        l.views[size_t(k)].centre_px = glm::ivec2(k * big + big / 2, big / 2);
    }
    return l;
}

glm::ivec2 canvas_pixel(const Layout& l, int view, int x, int y) {
    // Doubled coordinates keep pixel centres integral: a centre sits at 2i + 1.
    glm::ivec2 d2(2 * x + 1 - l.view_width, 2 * y + 1 - l.view_height);
    glm::ivec2 c2 = l.views[size_t(view)].m * d2 + 2 * l.views[size_t(view)].centre_px;
    return glm::ivec2((c2.x - 1) >> 1, (c2.y - 1) >> 1);
}

void compose(const Layout& l, std::span<const glm::vec3* const> views, float exposure,
             ToneOperator op, uint8_t* canvas, size_t stride, bool clear_background) {
    for (int y = 0; clear_background && y < l.height; ++y) {
        uint8_t* row = canvas + size_t(y) * stride;
        std::memset(row, 0, size_t(l.width) * 4);
        for (int x = 0; x < l.width; ++x) row[4 * x + 3] = 255;
    }
    // A 4096-entry table of the sRGB curve keeps the per-pixel cost at a lookup.
    static const auto lut = [] {
        std::array<uint8_t, 4097> t{};
        for (int i = 0; i <= 4096; ++i) t[size_t(i)] = encode_srgb8(float(i) / 4096.0f);
        return t;
    }();
    for (int k = 0; k < 4 && k < int(views.size()); ++k) {
        const glm::vec3* v = views[size_t(k)];
        if (!v) continue;
        for (int y = 0; y < l.view_height; ++y)
            for (int x = 0; x < l.view_width; ++x) {
                glm::ivec2 c = canvas_pixel(l, k, x, y);
                if (c.x < 0 || c.y < 0 || c.x >= l.width || c.y >= l.height) continue;
                glm::vec3 t = tone_map(v[size_t(y) * size_t(l.view_width) + size_t(x)], exposure, op);
                uint8_t* p = canvas + size_t(c.y) * stride + size_t(c.x) * 4;
                p[0] = lut[size_t(t.r * 4096.0f + 0.5f)];
                p[1] = lut[size_t(t.g * 4096.0f + 0.5f)];
                p[2] = lut[size_t(t.b * 4096.0f + 0.5f)];
            }
    }
}

}  // namespace holo::compositor
