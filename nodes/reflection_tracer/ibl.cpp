#include "nodes/reflection_tracer/ibl.hpp"

#include <cstdio>
#include <cstring>
#include <memory>

#include "nodes/reflection_tracer/parallel.hpp"
#include "shared/core/atomic_file.hpp"
#include "shared/material/ggx.hpp"

namespace holo::rt {

glm::vec3 equirect_direction(float u, float v, int width, int height) {
    float phi = (0.5f - u / float(width)) * 2.0f * ggx::kPi;
    float theta = v / float(height) * ggx::kPi;
    float st = std::sin(theta);
    return {st * std::cos(phi), st * std::sin(phi), std::cos(theta)};
}

glm::vec2 equirect_pixel(const glm::vec3& d, int width, int height) {
    float phi = std::atan2(d.y, d.x);
    float theta = std::acos(std::clamp(d.z, -1.0f, 1.0f));
    return {(0.5f - phi / (2.0f * ggx::kPi)) * float(width), theta / ggx::kPi * float(height)};
}

glm::vec2 equirect_unit(const glm::vec3& d) {
    float phi = std::atan2(d.y, d.x);
    float theta = std::acos(std::clamp(d.z, -1.0f, 1.0f));
    return {0.5f - phi / (2.0f * ggx::kPi), theta / ggx::kPi};
}

namespace {
// atan(x) for x >= 0 (Cephes' atanf: reduction to |x| <= tan(pi / 8), then a degree-9 odd
// polynomial; within 2 float ulps of the true value).
inline float atan_nonneg(float x) {
    float base = 0.0f;
    if (x > 2.414213562373095f) {
        base = 0.5f * ggx::kPi;
        x = -1.0f / x;
    } else if (x > 0.4142135623730950f) {
        base = 0.25f * ggx::kPi;
        x = (x - 1.0f) / (x + 1.0f);
    }
    const float z = x * x;
    return base + ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                    3.33329491539e-1f) * z * x + x);
}

// atan2(y, x) in (-pi, pi] from atan_nonneg.
inline float atan2_fast(float y, float x) {
    const float ax = std::abs(x), ay = std::abs(y);
    float a;
    if (ax >= ay) a = ax > 0.0f ? atan_nonneg(ay / ax) : 0.0f;
    else a = 0.5f * ggx::kPi - atan_nonneg(ax / ay);
    if (x < 0.0f) a = ggx::kPi - a;
    return y < 0.0f ? -a : a;
}
}  // namespace

glm::vec2 equirect_unit_fast(const glm::vec3& d) {
    const float phi = atan2_fast(d.y, d.x);
    const float theta = std::acos(std::clamp(d.z, -1.0f, 1.0f));  // as equirect_unit's
    return {0.5f - phi / (2.0f * ggx::kPi), theta / ggx::kPi};
}

namespace {

// sample_bilinear_wrap_x's arithmetic, with the wrap of a column at most one width outside the
// map (all an equirect_unit coordinate in [0, 1] gives) by a compare instead of a division.
glm::vec3 sample_unit(const Image3& img, const glm::vec2& uv) {
    const float x = uv.x * float(img.width), y = uv.y * float(img.height);
    float fx = x - 0.5f, fy = y - 0.5f;
    float x0f = std::floor(fx), y0f = std::floor(fy);
    float ax = fx - x0f, ay = fy - y0f;
    int x0 = int(x0f), y0 = int(y0f);
    const int w = img.width;
    auto wrap = [w](int v) {
        if (v < 0) v += w;
        if (v >= w) v -= w;
        if (v < 0 || v >= w) { v %= w; if (v < 0) v += w; }  // farther out: as the general wrap
        return v;
    };
    int xa = wrap(x0), xb = wrap(x0 + 1);
    int ya = std::clamp(y0, 0, img.height - 1), yb = std::clamp(y0 + 1, 0, img.height - 1);
    const glm::vec3* ra = &img.px[size_t(ya) * size_t(w)];
    const glm::vec3* rb = &img.px[size_t(yb) * size_t(w)];
    glm::vec3 top = ra[xa] * (1.0f - ax) + ra[xb] * ax;
    glm::vec3 bot = rb[xa] * (1.0f - ax) + rb[xb] * ax;
    return top * (1.0f - ay) + bot * ay;
}

// sample_unit's texels and weights, and their replay.
void unit_taps(const Image3& img, const glm::vec2& uv, uint16_t xs[2], uint16_t ys[2], float& ax,
               float& ay) {
    const float x = uv.x * float(img.width), y = uv.y * float(img.height);
    float fx = x - 0.5f, fy = y - 0.5f;
    float x0f = std::floor(fx), y0f = std::floor(fy);
    ax = fx - x0f;
    ay = fy - y0f;
    int x0 = int(x0f), y0 = int(y0f);
    const int w = img.width;
    auto wrap = [w](int v) {
        v %= w;
        return v < 0 ? v + w : v;
    };
    xs[0] = uint16_t(wrap(x0));
    xs[1] = uint16_t(wrap(x0 + 1));
    ys[0] = uint16_t(std::clamp(y0, 0, img.height - 1));
    ys[1] = uint16_t(std::clamp(y0 + 1, 0, img.height - 1));
}

glm::vec3 sample_taps(const Image3& img, const uint16_t xs[2], const uint16_t ys[2], float ax,
                      float ay) {
    const glm::vec3* ra = &img.px[size_t(ys[0]) * size_t(img.width)];
    const glm::vec3* rb = &img.px[size_t(ys[1]) * size_t(img.width)];
    glm::vec3 top = ra[xs[0]] * (1.0f - ax) + ra[xs[1]] * ax;
    glm::vec3 bot = rb[xs[0]] * (1.0f - ax) + rb[xs[1]] * ax;
    return top * (1.0f - ay) + bot * ay;
}

glm::vec3 lookup_lod(const std::vector<Image3>& chain, const glm::vec3& d, float lod) {
    lod = std::clamp(lod, 0.0f, float(chain.size() - 1));
    int l0 = int(lod);
    int l1 = std::min(l0 + 1, int(chain.size()) - 1);
    float f = lod - float(l0);
    const glm::vec2 uv = equirect_unit(d);
    glm::vec3 a = sample_unit(chain[size_t(l0)], uv);
    if (f <= 0.0f || l1 == l0) return a;
    return a * (1.0f - f) + sample_unit(chain[size_t(l1)], uv) * f;
}

// lookup_lod at an equirect_unit_fast direction (the foreground's share of a prefiltered level).
glm::vec3 lookup_lod_fast(const std::vector<Image3>& chain, const glm::vec3& d, float lod) {
    lod = std::clamp(lod, 0.0f, float(chain.size() - 1));
    int l0 = int(lod);
    int l1 = std::min(l0 + 1, int(chain.size()) - 1);
    float f = lod - float(l0);
    const glm::vec2 uv = equirect_unit_fast(d);
    glm::vec3 a = sample_unit(chain[size_t(l0)], uv);
    if (f <= 0.0f || l1 == l0) return a;
    return a * (1.0f - f) + sample_unit(chain[size_t(l1)], uv) * f;
}

void box_downsample(const Image3& s, Image3& d) {
    for (int y = 0; y < d.height; ++y)
        for (int x = 0; x < d.width; ++x)
            d.at(x, y) = (s.at(2 * x, 2 * y) + s.at(2 * x + 1, 2 * y) + s.at(2 * x, 2 * y + 1) +
                          s.at(2 * x + 1, 2 * y + 1)) * 0.25f;
}
}  // namespace

glm::vec3 EnvPyramid::lookup(const glm::vec3& d, float roughness) const {
    if (levels.empty()) return glm::vec3(0.0f);
    return lookup_unit(equirect_unit(d), roughness);
}

glm::vec3 EnvPyramid::lookup_unit(const glm::vec2& uv, float roughness) const {
    if (levels.empty()) return glm::vec3(0.0f);
    float f = std::clamp(roughness, 0.0f, 1.0f) * float(levels.size() - 1);
    int l0 = std::min(int(f), int(levels.size()) - 1);
    int l1 = std::min(l0 + 1, int(levels.size()) - 1);
    float t = f - float(l0);
    glm::vec3 a = sample_unit(levels[size_t(l0)], uv);
    if (t <= 1e-6f || l1 == l0) return a;
    return a * (1.0f - t) + sample_unit(levels[size_t(l1)], uv) * t;
}

EnvPyramid::Taps EnvPyramid::taps_unit(const glm::vec2& uv, float roughness) const {
    Taps t;
    if (levels.empty()) return t;
    float f = std::clamp(roughness, 0.0f, 1.0f) * float(levels.size() - 1);
    int l0 = std::min(int(f), int(levels.size()) - 1);
    int l1 = std::min(l0 + 1, int(levels.size()) - 1);
    t.t = f - float(l0);
    t.level[0] = uint8_t(l0);
    t.level[1] = uint8_t(l1);
    t.count = (t.t <= 1e-6f || l1 == l0) ? 1 : 2;
    for (int k = 0; k < t.count; ++k)
        unit_taps(levels[t.level[k]], uv, t.x[k], t.y[k], t.ax[k], t.ay[k]);
    return t;
}

glm::vec3 EnvPyramid::lookup_taps(const Taps& t) const {
    if (t.count == 0) return glm::vec3(0.0f);
    glm::vec3 a = sample_taps(levels[t.level[0]], t.x[0], t.y[0], t.ax[0], t.ay[0]);
    if (t.count == 1) return a;
    return a * (1.0f - t.t) + sample_taps(levels[t.level[1]], t.x[1], t.y[1], t.ax[1], t.ay[1]) * t.t;
}

std::vector<Image3> box_mip_chain(const Image3& img, int min_width) {
    std::vector<Image3> chain{img};
    while (chain.back().width / 2 >= std::max(min_width, 2) && chain.back().height / 2 >= 1) {
        const Image3& s = chain.back();
        Image3 d(s.width / 2, s.height / 2);
        box_downsample(s, d);
        chain.push_back(std::move(d));
    }
    return chain;
}

LobeTable make_lobe_table(float roughness, int samples, int source_width, int source_height,
                          int chain_levels) {
    // Filtered importance sampling (Krivanek & Colbert 2008): each sample reads the source mip
    // whose texel covers the sample's share of solid angle, so few samples give no fireflies.
    LobeTable t;
    const float texel_solid_angle = 4.0f * ggx::kPi / float(source_width * source_height);
    const uint32_t n = uint32_t(std::max(samples, 1));
    const glm::vec3 wo(0.0f, 0.0f, 1.0f);
    const float alpha = ggx::alpha_from_roughness(roughness);
    const ggx::Material mat{glm::vec3(1.0f), roughness};
    for (uint32_t i = 0; i < n; ++i) {
        glm::vec2 xi = hammersley(i, n);
        ggx::Sample s = ggx::sample(mat, wo, xi.x, xi.y);
        if (s.wi.z <= 0.0f) continue;
        float pdf = ggx::pdf_visible(wo, s.wi, alpha);
        float lod = pdf > 0.0f ? 0.5f * std::log2(1.0f / (float(n) * pdf * texel_solid_angle)) + 1.0f
                               : float(chain_levels - 1);
        t.taps.push_back({s.wi, s.weight.x, lod});
        t.max_angle_rad = std::max(t.max_angle_rad, std::acos(std::clamp(s.wi.z, -1.0f, 1.0f)));
        t.max_lod = std::max(t.max_lod, lod);
    }
    return t;
}

glm::vec3 prefilter_texel(const std::vector<Image3>& chain, const LobeTable& lobe,
                          const glm::vec3& r) {
    glm::vec3 t, b;
    ggx::basis(r, t, b);
    glm::vec3 sum(0.0f);
    float wsum = 0.0f;
    for (const LobeTable::Tap& tap : lobe.taps) {
        glm::vec3 d = t * tap.wi.x + b * tap.wi.y + r * tap.wi.z;
        sum += lookup_lod(chain, d, tap.lod) * tap.weight;
        wsum += tap.weight;
    }
    return wsum > 0.0f ? sum / wsum : glm::vec3(0.0f);
}

EnvPyramid prefilter_environment(const Image3& panorama, const PrefilterOptions& opt) {
    EnvPyramid out;
    const int levels = std::max(opt.levels, 1);
    out.levels.push_back(panorama);
    if (levels == 1) return out;
    std::vector<Image3> chain = box_mip_chain(panorama, 8);
    for (int m = 1; m < levels; ++m) {
        float roughness = float(m) / float(levels - 1);
        const LobeTable lobe = make_lobe_table(roughness, opt.samples, panorama.width,
                                               panorama.height, int(chain.size()));
        int w = std::max(opt.min_width, opt.base_width >> (m - 1));
        w = std::min(w, panorama.width);
        Image3 level(w, std::max(w / 2, 1));
        parallel_for(level.height, opt.threads, [&](int y) {
            for (int x = 0; x < level.width; ++x) {
                glm::vec3 r = equirect_direction(float(x) + 0.5f, float(y) + 0.5f, level.width,
                                                 level.height);
                level.at(x, y) = prefilter_texel(chain, lobe, r);
            }
        }, 2);
        out.levels.push_back(std::move(level));
    }
    return out;
}

std::vector<DynamicEnvironment::Cone> DynamicEnvironment::tile_cones(int width, int height,
                                                                     int tile, int& tiles_x,
                                                                     int& tiles_y) {
    tiles_x = (width + tile - 1) / tile;
    tiles_y = (height + tile - 1) / tile;
    std::vector<Cone> cones;
    cones.reserve(size_t(tiles_x) * size_t(tiles_y));
    for (int ty = 0; ty < tiles_y; ++ty)
        for (int tx = 0; tx < tiles_x; ++tx) {
            const float x0 = float(tx * tile), x1 = float(std::min(width, (tx + 1) * tile));
            const float y0 = float(ty * tile), y1 = float(std::min(height, (ty + 1) * tile));
            Cone c;
            c.axis = equirect_direction(0.5f * (x0 + x1), 0.5f * (y0 + y1), width, height);
            // The farthest direction of a latitude-longitude box from its centre lies on its
            // boundary: walk it densely, then widen by a margin for the walk's own spacing.
            float r = 0.0f;
            constexpr int kSteps = 16;
            for (int i = 0; i <= kSteps; ++i) {
                const float a = float(i) / float(kSteps);
                const glm::vec2 pts[4] = {{x0 + a * (x1 - x0), y0}, {x0 + a * (x1 - x0), y1},
                                          {x0, y0 + a * (y1 - y0)}, {x1, y0 + a * (y1 - y0)}};
                for (const glm::vec2& p : pts) {
                    glm::vec3 d = equirect_direction(p.x, p.y, width, height);
                    r = std::max(r, std::acos(std::clamp(glm::dot(d, c.axis), -1.0f, 1.0f)));
                }
            }
            c.radius = r * 1.05f + 2.0f * ggx::kPi / float(width);
            cones.push_back(c);
        }
    return cones;
}

void DynamicEnvironment::set_static(const Image3& s, const PrefilterOptions& opt) {
    static_ = prefilter_environment(s, opt);
    env_ = static_;
    delta_chain_ = box_mip_chain(s, 8);
    for (Image3& l : delta_chain_) std::fill(l.px.begin(), l.px.end(), glm::vec3(0.0f));
    tiles0_ = tile_cones(s.width, s.height, kTile0, tiles_x0_, tiles_y0_);
    active_.assign(tiles0_.size(), 0);
    active_list_.clear();
    active_list_.reserve(tiles0_.size());
    levels_.assign(static_.levels.size(), Level{});
    const int n = int(static_.levels.size());
    levels_[0].dirs.resize(s.px.size());
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            levels_[0].dirs[size_t(y) * size_t(s.width) + size_t(x)] =
                equirect_direction(float(x) + 0.5f, float(y) + 0.5f, s.width, s.height);
    const int top = int(delta_chain_.size()) - 1;
    for (int m = 1; m < n; ++m) {
        Level& L = levels_[size_t(m)];
        const Image3& img = static_.levels[size_t(m)];
        L.lobe = make_lobe_table(float(m) / float(n - 1), opt.samples, s.width, s.height,
                                 int(delta_chain_.size()));
        L.weight_sum = 0.0f;
        for (const LobeTable::Tap& t : L.lobe.taps) L.weight_sum += t.weight;
        // A tap at lod l reads mips floor(l) and floor(l) + 1 (clamped to the chain) bilinearly:
        // the 2 x 2 texels around it, whose extent lies within 1.5 texels of that mip in either
        // axis (2^mip source texels, at most 2 pi / width radians each), so within
        // sqrt(2) 1.5 < 2.25 such texels of the tap's direction.
        auto reach = [&](const LobeTable::Tap& t) {
            const float lod = std::clamp(t.lod, 0.0f, float(top));
            const int mip = std::min(int(lod) + 1, top);
            return std::acos(std::clamp(t.wi.z, -1.0f, 1.0f)) +
                   2.25f * float(1 << mip) * 2.0f * ggx::kPi / float(s.width);
        };
        std::stable_sort(L.lobe.taps.begin(), L.lobe.taps.end(),
                         [&](const LobeTable::Tap& a, const LobeTable::Tap& b) {
                             return reach(a) > reach(b);
                         });
        L.reach.clear();
        for (const LobeTable::Tap& t : L.lobe.taps) L.reach.push_back(reach(t));
        L.tiles = tile_cones(img.width, img.height, kTile, L.tiles_x, L.tiles_y);
        L.taps.assign(L.tiles.size(), 0);
        L.had_taps.assign(L.tiles.size(), 0);
        L.dirs.resize(img.px.size());
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)
                L.dirs[size_t(y) * size_t(img.width) + size_t(x)] =
                    equirect_direction(float(x) + 0.5f, float(y) + 0.5f, img.width, img.height);
    }
}

void DynamicEnvironment::clear_marks() { std::fill(active_.begin(), active_.end(), 0); }

void DynamicEnvironment::update(int threads, uint32_t level_mask) {
    const Image3& e0 = env_.levels[0];
    const Image3& s0 = static_.levels[0];
    Image3& d0 = delta_chain_[0];
    active_list_.clear();
    for (size_t t = 0; t < active_.size(); ++t)
        if (active_[t]) active_list_.push_back(uint32_t(t));
    // D = E - S on the marked tiles, 0 elsewhere (E = S there by contract).
    for (int y = 0; y < d0.height; ++y) {
        const size_t row = size_t(y / kTile0) * size_t(tiles_x0_);
        for (int x = 0; x < d0.width; ++x) {
            const size_t i = size_t(y) * size_t(d0.width) + size_t(x);
            d0.px[i] = active_[row + size_t(x / kTile0)] ? e0.px[i] - s0.px[i] : glm::vec3(0.0f);
        }
    }
    for (size_t l = 1; l < delta_chain_.size(); ++l) box_downsample(delta_chain_[l - 1], delta_chain_[l]);

    size_t summed = 0, total = 0;
    for (size_t m = 1; m < levels_.size(); ++m) {
        Level& L = levels_[m];
        std::swap(L.taps, L.had_taps);
        if (m >= 32 || !(level_mask & (1u << m))) {  // not read this frame: S's alone
            std::fill(L.taps.begin(), L.taps.end(), uint16_t(0));
            Image3& out = env_.levels[m];
            for (size_t o = 0; o < L.tiles.size(); ++o) {
                if (!L.had_taps[o]) continue;
                const int tx = int(o) % L.tiles_x, ty = int(o) / L.tiles_x;
                for (int y = ty * kTile; y < std::min(out.height, (ty + 1) * kTile); ++y)
                    for (int x = tx * kTile; x < std::min(out.width, (tx + 1) * kTile); ++x)
                        out.at(x, y) = static_.levels[m].at(x, y);
            }
            continue;
        }
        const size_t n_taps = L.lobe.taps.size();
        for (size_t o = 0; o < L.tiles.size(); ++o) {
            // The nearest a texel of this tile comes to a marked tile, in radians: the taps
            // that reach at least that far are the ones that can read D.
            float gap = 1e9f;
            for (uint32_t a : active_list_) {
                const float cosang = std::clamp(glm::dot(L.tiles[o].axis, tiles0_[a].axis), -1.0f, 1.0f);
                gap = std::min(gap, std::acos(cosang) - L.tiles[o].radius - tiles0_[a].radius);
                if (gap <= 0.0f) break;
            }
            size_t k = 0;
            while (k < n_taps && L.reach[k] >= gap) ++k;
            L.taps[o] = uint16_t(std::min<size_t>(k, 65535));
        }
        const Image3& s = static_.levels[m];
        Image3& out = env_.levels[m];
        parallel_for(out.height, threads, [&](int y) {
            const size_t row = size_t(y / kTile) * size_t(L.tiles_x);
            for (int x = 0; x < out.width; ++x) {
                const size_t t = row + size_t(x / kTile);
                const size_t i = size_t(y) * size_t(out.width) + size_t(x);
                if (L.taps[t] > 0) {
                    const glm::vec3& r = L.dirs[i];
                    glm::vec3 tb, bb;
                    ggx::basis(r, tb, bb);
                    glm::vec3 sum(0.0f);
                    for (size_t k = 0; k < L.taps[t]; ++k) {
                        const LobeTable::Tap& tap = L.lobe.taps[k];
                        glm::vec3 d = tb * tap.wi.x + bb * tap.wi.y + r * tap.wi.z;
                        sum += (fast_longitude_ ? lookup_lod_fast(delta_chain_, d, tap.lod)
                                                : lookup_lod(delta_chain_, d, tap.lod)) *
                               tap.weight;
                    }
                    out.px[i] = s.px[i] + (L.weight_sum > 0.0f ? sum / L.weight_sum : glm::vec3(0.0f));
                } else if (L.had_taps[t] > 0) {
                    out.px[i] = s.px[i];
                }
            }
        }, 2);
        for (size_t o = 0; o < L.tiles.size(); ++o) {
            const int tx = int(o) % L.tiles_x, ty = int(o) / L.tiles_x;
            const size_t texels = size_t(std::min(kTile, out.width - tx * kTile)) *
                                  size_t(std::min(kTile, out.height - ty * kTile));
            total += texels * n_taps;
            summed += texels * L.taps[o];
        }
    }
    recomputed_share_ = total ? double(summed) / double(total) : 0.0;
}

glm::vec2 integrate_dfg(float n_dot_v, float roughness, int samples) {
    n_dot_v = std::clamp(n_dot_v, 1e-4f, 1.0f);
    glm::vec3 wo(std::sqrt(1.0f - n_dot_v * n_dot_v), 0.0f, n_dot_v);
    // F0 = 1 in x gives G2/G1 (= A + B); F0 = 0 in y gives the Schlick term alone (= B).
    ggx::Material probe{glm::vec3(1.0f, 0.0f, 0.0f), roughness};
    double ab = 0.0, b = 0.0;
    uint32_t n = uint32_t(std::max(samples, 1));
    for (uint32_t i = 0; i < n; ++i) {
        glm::vec2 xi = hammersley(i, n);
        ggx::Sample s = ggx::sample(probe, wo, xi.x, xi.y);
        ab += s.weight.x;
        b += s.weight.y;
    }
    return {float((ab - b) / n), float(b / n)};
}

DfgLut build_dfg_lut(int size, int samples) {
    DfgLut lut;
    lut.size = std::max(size, 2);
    lut.ab.resize(size_t(lut.size) * size_t(lut.size));
    for (int j = 0; j < lut.size; ++j)
        for (int i = 0; i < lut.size; ++i)
            lut.ab[size_t(j) * size_t(lut.size) + size_t(i)] =
                integrate_dfg((float(i) + 0.5f) / float(lut.size), float(j) / float(lut.size - 1),
                              samples);
    return lut;
}

glm::vec2 DfgLut::lookup(float n_dot_v, float roughness) const {
    if (size == 0) return {1.0f, 0.0f};
    float fx = std::clamp(n_dot_v * float(size) - 0.5f, 0.0f, float(size - 1));
    float fy = std::clamp(roughness, 0.0f, 1.0f) * float(size - 1);
    int x0 = std::min(int(fx), size - 1), y0 = std::min(int(fy), size - 1);
    int x1 = std::min(x0 + 1, size - 1), y1 = std::min(y0 + 1, size - 1);
    float ax = fx - float(x0), ay = fy - float(y0);
    auto at = [&](int x, int y) { return ab[size_t(y) * size_t(size) + size_t(x)]; };
    return (at(x0, y0) * (1.0f - ax) + at(x1, y0) * ax) * (1.0f - ay) +
           (at(x0, y1) * (1.0f - ax) + at(x1, y1) * ax) * ay;
}

uint64_t prefilter_key(const Image3& panorama, const PrefilterOptions& opt) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&](const void* p, size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) { h ^= b[i]; h *= 1099511628211ull; }
    };
    int hdr[6] = {panorama.width, panorama.height, opt.levels, opt.base_width, opt.min_width,
                  opt.samples};
    mix(hdr, sizeof(hdr));
    mix(panorama.px.data(), panorama.px.size() * sizeof(glm::vec3));
    return h;
}

namespace {
constexpr char kMagic[8] = {'H', 'O', 'L', 'O', 'E', 'N', 'V', '1'};
struct FileCloser { void operator()(std::FILE* f) const { if (f) std::fclose(f); } };
using File = std::unique_ptr<std::FILE, FileCloser>;
}  // namespace

Result<EnvPyramid> load_env_pyramid(const std::string& path, uint64_t key) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) return make_error("{}: cannot open prefilter cache", path);
    char magic[8];
    uint64_t k = 0;
    uint32_t count = 0;
    if (std::fread(magic, 8, 1, f.get()) != 1 || std::memcmp(magic, kMagic, 8) != 0 ||
        std::fread(&k, 8, 1, f.get()) != 1 || std::fread(&count, 4, 1, f.get()) != 1)
        return make_error("{}: not a prefilter cache", path);
    if (k != key) return make_error("{}: cache is for another panorama or options", path);
    EnvPyramid p;
    for (uint32_t i = 0; i < count; ++i) {
        int32_t wh[2];
        if (std::fread(wh, 4, 2, f.get()) != 2 || wh[0] <= 0 || wh[1] <= 0 || wh[0] > 65536 ||
            wh[1] > 65536)
            return make_error("{}: truncated prefilter cache", path);
        Image3 img(wh[0], wh[1]);
        if (std::fread(img.px.data(), sizeof(glm::vec3), img.px.size(), f.get()) != img.px.size())
            return make_error("{}: truncated prefilter cache", path);
        p.levels.push_back(std::move(img));
    }
    return p;
}

Result<void> save_env_pyramid(const std::string& path, uint64_t key, const EnvPyramid& p) {
    // A name of this process's own: tracers of parallel runs save the same pyramid at once.
    const std::string tmp = files::temp_path_for(path).string();
    {
        File f(std::fopen(tmp.c_str(), "wb"));
        if (!f) return make_error("{}: cannot write prefilter cache", tmp);
        uint32_t count = uint32_t(p.levels.size());
        bool ok = std::fwrite(kMagic, 8, 1, f.get()) == 1 && std::fwrite(&key, 8, 1, f.get()) == 1 &&
                  std::fwrite(&count, 4, 1, f.get()) == 1;
        for (const Image3& img : p.levels) {
            int32_t wh[2] = {img.width, img.height};
            ok = ok && std::fwrite(wh, 4, 2, f.get()) == 2 &&
                 std::fwrite(img.px.data(), sizeof(glm::vec3), img.px.size(), f.get()) ==
                     img.px.size();
        }
        if (!ok) {
            std::remove(tmp.c_str());
            return make_error("{}: short write of prefilter cache", tmp);
        }
    }
    return files::commit_temp(tmp, path);
}

}  // namespace holo::rt
