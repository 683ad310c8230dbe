#include "shared/image/kawase.hpp"

#include <algorithm>

namespace holo::image {

float kawase_variance(int level) {
    if (level <= 0) return 0.0f;
    float v = 0.0f;
    for (int j = 1; j <= level; ++j) {
        float s = float(1 << (j - 1));
        v += s * s / 4.0f + 2.0f * s * s;
    }
    float big = float(1 << level);
    return v + (big * big - 1.0f) / 6.0f;  // bilinear read, sampled at unit steps
}

float layer_for_sigma(float sigma_px, int levels) {
    if (levels <= 1 || !(sigma_px > 0.0f)) return 0.0f;
    float prev = 0.0f;
    for (int l = 1; l < levels; ++l) {
        float s = kawase_sigma(l);
        if (sigma_px <= s) return float(l - 1) + (sigma_px - prev) / (s - prev);
        prev = s;
    }
    return float(levels - 1);
}

namespace {

template <typename T>
void pass_rows(const Image<T>& src, Image<T>& dst, int k) {
    const int w = src.width;
    for (int y = 0; y < src.height; ++y) {
        const T* s = &src.px[size_t(y) * size_t(w)];
        T* d = &dst.px[size_t(y) * size_t(w)];
        for (int x = 0; x < w; ++x) {
            int a = std::max(x - k - 1, 0), b = std::max(x - k, 0);
            int c = std::min(x + k, w - 1), e = std::min(x + k + 1, w - 1);
            d[x] = (s[a] + s[b] + s[c] + s[e]) * 0.25f;
        }
    }
}

template <typename T>
void pass_cols(const Image<T>& src, Image<T>& dst, int k) {
    const int w = src.width, h = src.height;
    for (int y = 0; y < h; ++y) {
        const T* a = &src.px[size_t(std::max(y - k - 1, 0)) * size_t(w)];
        const T* b = &src.px[size_t(std::max(y - k, 0)) * size_t(w)];
        const T* c = &src.px[size_t(std::min(y + k, h - 1)) * size_t(w)];
        const T* e = &src.px[size_t(std::min(y + k + 1, h - 1)) * size_t(w)];
        T* d = &dst.px[size_t(y) * size_t(w)];
        for (int x = 0; x < w; ++x) d[x] = (a[x] + b[x] + c[x] + e[x]) * 0.25f;
    }
}

}  // namespace

template <typename T>
void kawase_pass(const Image<T>& src, Image<T>& dst, int k, Image<T>& scratch) {
    if (dst.width != src.width || dst.height != src.height) dst = Image<T>(src.width, src.height);
    if (scratch.width != src.width || scratch.height != src.height)
        scratch = Image<T>(src.width, src.height);
    pass_rows(src, scratch, k);
    pass_cols(scratch, dst, k);
}
template void kawase_pass(const ImageF&, ImageF&, int, ImageF&);
template void kawase_pass(const Image3&, Image3&, int, Image3&);

template <typename T>
Image<T> halve(const Image<T>& s) {
    Image<T> d((s.width + 1) / 2, (s.height + 1) / 2);
    for (int y = 0; y < d.height; ++y) {
        int y0 = 2 * y, y1 = std::min(2 * y + 1, s.height - 1);
        for (int x = 0; x < d.width; ++x) {
            int x0 = 2 * x, x1 = std::min(2 * x + 1, s.width - 1);
            d.at(x, y) = (s.at(x0, y0) + s.at(x1, y0) + s.at(x0, y1) + s.at(x1, y1)) * 0.25f;
        }
    }
    return d;
}
template ImageF halve(const ImageF&);
template Image3 halve(const Image3&);

namespace {

// The pyramids are built over the support of the mask only: every value outside the box of
// non-zero mask pixels is an exact zero (sums of zeros), so each layer computes the box its
// parent's support reaches (halving: the box / 2; the k = 0 Kawase pass: the box grown by one
// pixel) with the same float operations in the same order as halve() and kawase_pass(), and writes
// zeros elsewhere. Rows are processed as flat float arrays (C floats per pixel), which lets the
// compiler vectorise the interior of each row.

struct Box {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive; empty when x1 < x0
    bool empty() const { return x1 < x0 || y1 < y0; }
};

static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "Image3 rows are read as flat floats");

template <int C>
float* row_of(std::vector<float>& v, int w, int y) { return v.data() + size_t(y) * size_t(w) * C; }

// One layer's storage as flat floats (Image<glm::vec3> holds three floats per pixel).
template <typename T>
float* flat(Image<T>& img) { return reinterpret_cast<float*>(img.px.data()); }
template <typename T>
const float* flat(const Image<T>& img) { return reinterpret_cast<const float*>(img.px.data()); }

template <typename T>
void ensure_size(Image<T>& img, int w, int h) {
    if (img.width == w && img.height == h && img.px.size() == size_t(w) * size_t(h)) return;
    img.width = w;
    img.height = h;
    img.px.resize(size_t(w) * size_t(h));
}

// Zeroes row y (w pixels of C floats at `out`) outside box b; false when the whole row is
// outside (then it is all zero).
template <int C>
bool zero_outside(float* out, int w, int y, const Box& b) {
    if (b.empty() || y < b.y0 || y > b.y1) {
        std::fill(out, out + size_t(w) * C, 0.0f);
        return false;
    }
    std::fill(out, out + size_t(b.x0) * C, 0.0f);
    std::fill(out + size_t(b.x1 + 1) * C, out + size_t(w) * C, 0.0f);
    return true;
}

// 2x2 box halving of the support of `s` (w x h, C floats per pixel) into d ((w+1)/2 x (h+1)/2),
// zeros outside; returns d's support.
template <int C>
Box halve_box(const float* s, int w, int h, Box sb, float* d) {
    const int dw = (w + 1) / 2, dh = (h + 1) / 2;
    Box db;
    if (!sb.empty()) db = {sb.x0 / 2, sb.y0 / 2, sb.x1 / 2, sb.y1 / 2};
    for (int y = 0; y < dh; ++y) {
        float* out = d + size_t(y) * size_t(dw) * C;
        if (!zero_outside<C>(out, dw, y, db)) continue;
        const float* r0 = s + size_t(2 * y) * size_t(w) * C;
        const float* r1 = s + size_t(std::min(2 * y + 1, h - 1)) * size_t(w) * C;
        // Pixels whose right source column exists; the last one of an odd width clamps.
        const int xe = std::min(db.x1, w >= 2 ? (w - 2) / 2 : -1);
        for (int x = db.x0; x <= xe; ++x)
            for (int c = 0; c < C; ++c) {
                const int a = 2 * x * C + c, b = a + C;
                out[x * C + c] = (r0[a] + r0[b] + r1[a] + r1[b]) * 0.25f;
            }
        for (int x = std::max(db.x0, xe + 1); x <= db.x1; ++x)
            for (int c = 0; c < C; ++c) {
                const int a = 2 * x * C + c, b = std::min(2 * x + 1, w - 1) * C + c;
                out[x * C + c] = (r0[a] + r0[b] + r1[a] + r1[b]) * 0.25f;
            }
    }
    return db;
}

// The k = 0 Kawase pass (kawase_pass's rows then columns) of the support of `s` (w x h) into d,
// zeros outside; `tmp` holds the row pass. Returns d's support.
template <int C>
Box kawase0_box(const float* s, int w, int h, Box sb, float* d, std::vector<float>& tmp,
                std::vector<float>& zero) {
    Box db;
    if (!sb.empty())
        db = {std::max(sb.x0 - 1, 0), std::max(sb.y0 - 1, 0), std::min(sb.x1 + 1, w - 1),
              std::min(sb.y1 + 1, h - 1)};
    if (tmp.size() < size_t(w) * size_t(h) * C) tmp.resize(size_t(w) * size_t(h) * C);
    if (zero.size() < size_t(w) * C) zero.assign(size_t(w) * C, 0.0f);
    if (!db.empty())
        for (int y = sb.y0; y <= sb.y1; ++y) {  // rows outside the support stay zero
            const float* in = s + size_t(y) * size_t(w) * C;
            float* out = row_of<C>(tmp, w, y);
            for (int x = db.x0; x <= db.x1; ++x) {
                if (x == 0 || x == w - 1) {  // clamped taps
                    const int a = std::max(x - 1, 0) * C, b = x * C, e = std::min(x + 1, w - 1) * C;
                    for (int c = 0; c < C; ++c)
                        out[x * C + c] = (in[a + c] + in[b + c] + in[b + c] + in[e + c]) * 0.25f;
                    continue;
                }
                const int hi = std::min(db.x1, w - 2);  // interior run: no clamping
                for (int i = x * C; i < (hi + 1) * C; ++i)
                    out[i] = (in[i - C] + in[i] + in[i] + in[i + C]) * 0.25f;
                x = hi;
            }
        }
    auto tmp_row = [&](int y) -> const float* {
        y = std::clamp(y, 0, h - 1);
        return (y < sb.y0 || y > sb.y1) ? zero.data() : row_of<C>(tmp, w, y);
    };
    for (int y = 0; y < h; ++y) {
        float* out = d + size_t(y) * size_t(w) * C;
        if (!zero_outside<C>(out, w, y, db)) continue;
        const float* a = tmp_row(y - 1);
        const float* b = tmp_row(y);
        const float* e = tmp_row(y + 1);
        for (int i = db.x0 * C; i < (db.x1 + 1) * C; ++i) out[i] = (a[i] + b[i] + b[i] + e[i]) * 0.25f;
    }
    return db;
}

template <int C>
struct ChainScratch {
    std::vector<float> half, tmp, zero;
};

// Layers 1..levels-1 from layer 0 (support `b0`), each halve() then kawase_pass(k = 0).
template <typename T, int C>
void build_chain_box(std::vector<Image<T>>& layers, Box b, ChainScratch<C>& sc) {
    for (size_t l = 1; l < layers.size(); ++l) {
        const Image<T>& src = layers[l - 1];
        const int w = (src.width + 1) / 2, h = (src.height + 1) / 2;
        if (sc.half.size() < size_t(w) * size_t(h) * C) sc.half.resize(size_t(w) * size_t(h) * C);
        b = halve_box<C>(flat(src), src.width, src.height, b, sc.half.data());
        ensure_size(layers[l], w, h);
        b = kawase0_box<C>(sc.half.data(), w, h, b, flat(layers[l]), sc.tmp, sc.zero);
    }
}

// Box of the pixels of `m` that are not zero (NaN counts as non-zero).
Box support(const ImageF& m) {
    Box b;
    b.x0 = m.width;
    b.y0 = m.height;
    for (int y = 0; y < m.height; ++y) {
        const float* r = &m.px[size_t(y) * size_t(m.width)];
        int first = -1, last = -1;
        for (int x = 0; x < m.width; ++x)
            if (!(r[x] == 0.0f)) {
                first = x;
                break;
            }
        if (first < 0) continue;
        for (int x = m.width - 1; x >= first; --x)
            if (!(r[x] == 0.0f)) {
                last = x;
                break;
            }
        b.x0 = std::min(b.x0, first);
        b.x1 = std::max(b.x1, last);
        b.y0 = std::min(b.y0, y);
        b.y1 = y;
    }
    if (b.x1 < 0) return Box{};
    return b;
}

}  // namespace

void build_foreground_pyramid(const Image3& color_linear, const ImageF& mask, int levels,
                              ForegroundPyramid& out) {
    levels = std::max(levels, 1);
    out.color_premul.resize(size_t(levels));
    out.weight.resize(size_t(levels));
    Image3& c0 = out.color_premul[0];
    ImageF& m0 = out.weight[0];
    ensure_size(c0, mask.width, mask.height);
    ensure_size(m0, mask.width, mask.height);
    // Layer 0 in full (clamped mask, premultiplied colour); its support is that of the mask.
    const Box b = support(mask);
    const int w = mask.width;
    for (int y = 0; y < mask.height; ++y) {
        const size_t r = size_t(y) * size_t(w);
        const bool in = !b.empty() && y >= b.y0 && y <= b.y1;
        const int x0 = in ? b.x0 : w, x1 = in ? b.x1 : w - 1;
        std::fill(&m0.px[r], &m0.px[r] + x0, 0.0f);
        std::fill(&c0.px[r], &c0.px[r] + x0, glm::vec3(0.0f));
        for (int x = x0; x <= x1; ++x) {
            const size_t i = r + size_t(x);
            float m = std::clamp(mask.px[i], 0.0f, 1.0f);
            m0.px[i] = m;
            c0.px[i] = m > 0.0f ? color_linear.px[i] * m : glm::vec3(0.0f);
        }
        if (x1 + 1 < w) {
            std::fill(&m0.px[r] + x1 + 1, &m0.px[r] + w, 0.0f);
            std::fill(&c0.px[r] + x1 + 1, &c0.px[r] + w, glm::vec3(0.0f));
        }
    }
    static thread_local ChainScratch<3> s3;
    static thread_local ChainScratch<1> s1;
    build_chain_box<glm::vec3, 3>(out.color_premul, b, s3);
    build_chain_box<float, 1>(out.weight, b, s1);
}

void build_weight_pyramid(const ImageF& mask, int levels, std::vector<ImageF>& layers) {
    layers.resize(size_t(std::max(levels, 1)));
    layers[0].width = mask.width;
    layers[0].height = mask.height;
    layers[0].px.assign(mask.px.begin(), mask.px.end());
    static thread_local ChainScratch<1> s1;
    build_chain_box<float, 1>(layers, support(mask), s1);
}

std::vector<ImageF> build_weight_pyramid(const ImageF& mask, int levels) {
    std::vector<ImageF> layers;
    build_weight_pyramid(mask, levels, layers);
    return layers;
}

FgSample sample_foreground(const ForegroundPyramid& p, float x, float y, float layer) {
    FgSample s;
    if (p.levels() == 0) return s;
    int l0 = std::clamp(int(layer), 0, p.levels() - 1);
    int l1 = std::min(l0 + 1, p.levels() - 1);
    float f = std::clamp(layer - float(l0), 0.0f, 1.0f);
    glm::vec3 c = sample_layer(p.color_premul[size_t(l0)], l0, x, y);
    float wgt = sample_layer(p.weight[size_t(l0)], l0, x, y);
    if (f > 0.0f && l1 != l0) {
        c = c * (1.0f - f) + sample_layer(p.color_premul[size_t(l1)], l1, x, y) * f;
        wgt = wgt * (1.0f - f) + sample_layer(p.weight[size_t(l1)], l1, x, y) * f;
    }
    s.weight = std::clamp(wgt, 0.0f, 1.0f);
    s.radiance = wgt > 1e-6f ? c / wgt : glm::vec3(0.0f);
    return s;
}

}  // namespace holo::image
