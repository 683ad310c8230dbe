#include "nodes/reflection_tracer/tracer.hpp"

#include <gtest/gtest.h>

#include <random>

#include "nodes/reflection_tracer/embree_backend.hpp"
#include "nodes/reflection_tracer/tests/ibl_reference.hpp"
#include "nodes/reflection_tracer/tests/trace_reference.hpp"

namespace holo::rt {
namespace {

glm::vec3 analytic_env(const glm::vec3& d) { return glm::vec3(0.5f) + 0.5f * d; }

Image3 analytic_panorama(int w) {
    Image3 p(w, w / 2);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x)
            p.at(x, y) = analytic_env(equirect_direction(x + 0.5f, y + 0.5f, p.width, p.height));
    return p;
}

StaticScene mirror_scene(float roughness, int levels = 2) {
    StaticScene s;
    s.materials = {ggx::Material{{0.95f, 0.64f, 0.54f}, roughness}};
    PrefilterOptions o;
    o.levels = levels;
    o.base_width = 64;
    o.min_width = 16;
    o.samples = 32;
    s.environment = prefilter_environment(analytic_panorama(512), o);
    s.lut = build_dfg_lut(32, 256);
    return s;
}

ViewCamera side_view(int size = 64) {
    return ViewCamera::look_at({3.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, 25.0f, size, size);
}

TEST(Tracer, MirrorSphereReflectsThePanoramaInClosedForm) {
    StaticScene scene = mirror_scene(0.0f);
    ViewCamera cam = side_view(64);
    HitBuffer hits;
    hit_points_sphere(cam, {0, 0, 0}, 0.5f, 0, hits);
    Foreground fg;  // none: IBL only
    TraceOptions opt;
    ViewBuffers v;
    trace_foreground(hits, scene, fg, opt, v);
    shade_static(hits, scene, opt, v);
    composite_view(hits, scene, opt, v);
    int checked = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            // Closed form, computed here independently of psi_r.
            glm::vec3 d = cam.ray_dir(x + 0.5f, y + 0.5f);
            float b = glm::dot(cam.eye, d), c = glm::dot(cam.eye, cam.eye) - 0.25f;
            size_t i = size_t(y) * cam.width + x;
            if (b * b - c < 0) {
                EXPECT_EQ(v.coverage[i], 0);
                continue;
            }
            glm::vec3 p = cam.eye + d * (-b - std::sqrt(b * b - c));
            glm::vec3 n = glm::normalize(p);
            float nv = glm::dot(n, -d);
            if (nv < 0.25f) continue;  // grazing: the LUT's n.v interpolation dominates
            glm::vec3 r = d - 2.0f * glm::dot(d, n) * n;
            glm::vec3 expect = analytic_env(r) * ggx::fresnel_schlick({0.95f, 0.64f, 0.54f}, nv);
            EXPECT_EQ(v.coverage[i], 255);
            EXPECT_EQ(v.phi_w.px[i], 0.0f);
            for (int ch = 0; ch < 3; ++ch)
                ASSERT_NEAR(v.psi_f.px[i][ch], expect[ch], 0.02f * expect[ch] + 2e-3f)
                    << x << "," << y << " ch " << ch;
            ++checked;
        }
    EXPECT_GT(checked, 1000);
}

// A wall of discs on the plane x = x_plane, spacing h.
Foreground disc_wall(float h, float half_extent, float x_plane = -2.0f, int camera = 0) {
    Foreground fg;
    for (float y = -half_extent; y <= half_extent; y += h)
        for (float z = -half_extent; z <= half_extent; z += h) {
            fg.discs.push_back({{x_plane, y, z}, 0.75f * h});
            fg.sources.push_back({uint8_t(camera), glm::vec3(1.0f, 0.0f, 0.0f)});
        }
    fg.grid.build(fg.discs);
    return fg;
}

TEST(PointGrid, ReflectedRaysHitThePlaneAtTheAnalyticPoint) {
    // Wall between the eye (x = 3) and the sphere: the rays reflected near the sphere's centre
    // come back towards +x and meet it.
    const float h = 0.01f, wall = 1.5f;
    Foreground fg = disc_wall(h, 1.5f, wall);
    ViewCamera cam = side_view(48);
    HitBuffer hits;
    hit_points_sphere(cam, {0, 0, 0}, 0.5f, 0, hits);
    int hit_count = 0;
    for (size_t i = 0; i < hits.valid.size(); ++i) {
        if (!hits.valid[i]) continue;
        glm::vec3 o = hits.position[i], d = hits.reflected[i];
        GridHit g = fg.grid.intersect(o, d, 1e-4f, 100.0f);
        bool expect_hit = false;
        glm::vec3 q;
        if (d.x > 1e-3f) {
            float t = (wall - o.x) / d.x;
            q = o + d * t;
            expect_hit = std::abs(q.y) < 1.5f - 2 * h && std::abs(q.z) < 1.5f - 2 * h;
        }
        if (expect_hit) {
            ASSERT_TRUE(g) << i;
            glm::vec3 p = o + d * g.t;
            // The disc hit is the closest approach to a disc within 0.75 h of the plane point.
            EXPECT_NEAR(p.y, q.y, 2 * h);
            EXPECT_NEAR(p.z, q.z, 2 * h);
            EXPECT_NEAR(glm::length(fg.discs[g.index].p - q), 0.0f, 0.75f * h / std::abs(d.x) + h);
            ++hit_count;
        } else if (d.x <= 0.0f) {
            EXPECT_FALSE(g) << i;
        }
    }
    EXPECT_GT(hit_count, 100) << "valid " << std::count(hits.valid.begin(), hits.valid.end(), 1)
                              << " grid " << fg.grid.dims().x << "x" << fg.grid.dims().y << "x"
                              << fg.grid.dims().z << " cell " << fg.grid.cell_size();
}

// The nearest disc a ray meets beyond t = 1e-4, testing every disc: (t, index), or (1e30, UINT32_MAX).
std::pair<float, uint32_t> brute_force_first_hit(const std::vector<Disc>& discs, const glm::vec3& o,
                                                 const glm::vec3& d) {
    float best = 1e30f;
    uint32_t idx = UINT32_MAX;
    for (uint32_t i = 0; i < discs.size(); ++i) {
        float t;
        if (hit_disc(discs[i], o, d, t) && t > 1e-4f && t < best) { best = t; idx = i; }
    }
    return {best, idx};
}

TEST(PointGrid, FirstHitEqualsBruteForceAndEmbree) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<Disc> discs;
    for (int i = 0; i < 5000; ++i)
        discs.push_back({{u(rng), u(rng), u(rng)}, 0.01f + 0.02f * (u(rng) + 1.0f)});
    PointGrid grid;
    grid.build(discs);
    DiscBvh bvh;
    bvh.build(discs, BuildQuality::kLow);
    int hits = 0;
    for (int r = 0; r < 2000; ++r) {
        glm::vec3 o(u(rng) * 3, u(rng) * 3, u(rng) * 3);
        glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
        auto [best, idx] = brute_force_first_hit(discs, o, d);
        GridHit g = grid.intersect(o, d, 1e-4f, 1e30f);
        ASSERT_EQ(g.index, idx) << r;
        if (g) {
            EXPECT_NEAR(g.t, best, 1e-5f);
            // Embree drops a few hits whose origin lies within a disc's radius (t of order r).
            if (best < 0.1f) continue;
            GridHit e = bvh.intersect(o, d, 1e-4f, 1e30f);
            ASSERT_TRUE(e) << r << " t " << best << " idx " << idx;
            EXPECT_NEAR(e.t, best, 2e-3f);
            ++hits;
        }
    }
    EXPECT_GT(hits, 100);
}

// intersect's AVX2 disc tests (two blocks of four at a time) give the SSE2 path's hits bit for bit:
// index and t of every ray, on a dense cloud (cells of many blocks, odd and even counts) and with
// many equal discs (ties in t between lanes and blocks).
TEST(PointGrid, Avx2DiscTestsGiveTheSse2Hits) {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int cloud = 0; cloud < 2; ++cloud) {
        std::vector<Disc> discs;
        for (int i = 0; i < 20000; ++i) {
            glm::vec3 p(u(rng), u(rng), 0.3f * u(rng));
            if (cloud == 1) p = glm::round(p * 20.0f) / 20.0f;  // duplicates: ties
            discs.push_back({p, 0.02f + 0.03f * (u(rng) + 1.0f)});
        }
        PointGrid grid;
        grid.build(discs, 24.0f);
        int hits = 0;
        for (int r = 0; r < 4000; ++r) {
            glm::vec3 o(u(rng) * 2, u(rng) * 2, u(rng) * 2);
            glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
            PointGrid::allow_avx2(false);
            const GridHit a = grid.intersect(o, d, 1e-4f, 1e30f);
            PointGrid::allow_avx2(true);
            const GridHit b = grid.intersect(o, d, 1e-4f, 1e30f);
            ASSERT_EQ(a.index, b.index) << "cloud " << cloud << " ray " << r;
            ASSERT_EQ(a.t, b.t) << "cloud " << cloud << " ray " << r;
            hits += a ? 1 : 0;
        }
        EXPECT_GT(hits, 500) << cloud;
    }
}

// A sparse cloud: small clusters far apart in a large box, so most of the grid is empty and the
// walk leaves empty cubes of many macro cells at once (the distance skip). Rays start inside and
// outside the box, some aimed at a cluster; the first hit must be brute force's, ray by ray.
TEST(PointGrid, EmptySpaceSkipKeepsTheFirstHitOfASparseCloud) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<Disc> discs;
    std::vector<glm::vec3> centres;
    for (int c = 0; c < 6; ++c) {
        glm::vec3 k(4.0f * u(rng), 4.0f * u(rng), 2.0f * u(rng));
        centres.push_back(k);
        for (int i = 0; i < 400; ++i)
            discs.push_back({k + 0.15f * glm::vec3(u(rng), u(rng), u(rng)), 0.01f + 0.01f * (u(rng) + 1.0f)});
    }
    // Two far corners stretch the bounds.
    discs.push_back({{-5.0f, -5.0f, -3.0f}, 0.02f});
    discs.push_back({{5.0f, 5.0f, 3.0f}, 0.02f});
    for (float per_cell : {1.0f, 8.0f}) {
        PointGrid grid;
        grid.build(discs, per_cell);
        int hits = 0;
        for (int r = 0; r < 4000; ++r) {
            glm::vec3 o(u(rng) * 7, u(rng) * 7, u(rng) * 4);
            glm::vec3 d = (r % 2 == 0)
                ? glm::normalize(centres[size_t(r / 2) % centres.size()] + 0.1f * glm::vec3(u(rng), u(rng), u(rng)) - o)
                : glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
            if (r % 7 == 0) d = glm::vec3(0.0f, 0.0f, d.z < 0.0f ? -1.0f : 1.0f);  // axis-parallel rays
            auto [best, idx] = brute_force_first_hit(discs, o, d);
            GridHit g = grid.intersect(o, d, 1e-4f, 1e30f);
            ASSERT_EQ(g.index, idx) << "ray " << r << " per_cell " << per_cell;
            if (g) {
                EXPECT_NEAR(g.t, best, 1e-5f);
                ++hits;
            }
        }
        EXPECT_GT(hits, 1000) << "per_cell " << per_cell;
    }
}

// The direction mask is a proof of a miss: a ray from inside the ball whose direction the mask
// clears finds no disc by brute force. Clusters 1-3 m from a ball of radius 0.3 m, rays from
// random points inside the ball, half of them aimed at a cluster.
TEST(PointGrid, DirectionMaskClearsOnlyDirectionsThatMissFromInsideTheBall) {
    std::mt19937 rng(23);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<Disc> discs;
    std::vector<glm::vec3> centres;
    while (centres.size() < 5) {
        glm::vec3 k(3.0f * u(rng), 3.0f * u(rng), 1.5f * u(rng));
        if (glm::length(k) < 1.0f) continue;
        centres.push_back(k);
        for (int i = 0; i < 300; ++i)
            discs.push_back({k + 0.2f * glm::vec3(u(rng), u(rng), u(rng)), 0.004f + 0.002f * u(rng)});
    }
    PointGrid grid;
    grid.build(discs, 8.0f, 0.04f);  // small cells and discs: tight cones, so a too-narrow one shows
    const glm::vec3 centre(0.05f, -0.02f, 0.1f);
    const float radius = 0.3f;
    DirectionMask mask = grid.direction_mask(centre, radius);
    ASSERT_FALSE(mask.all);
    int culled = 0, hits = 0;
    const int rays = 20000;
    for (int r = 0; r < rays; ++r) {
        glm::vec3 o;
        do o = glm::vec3(u(rng), u(rng), u(rng)); while (glm::length(o) > 1.0f || glm::length(o) < 1e-3f);
        // Every third origin on the ball's surface, where the reachable directions are widest.
        o = centre + radius * (r % 3 == 0 ? glm::normalize(o) : o);
        // Even rays aim at the centre of a random disc (a sure hit), odd rays anywhere.
        glm::vec3 d = (r % 2 == 0)
            ? glm::normalize(discs[size_t(rng() % discs.size())].p - o)
            : glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
        bool brute = false;
        for (const Disc& s : discs) {
            float t;
            if (hit_disc(s, o, d, t) && t > 1e-4f) { brute = true; break; }
        }
        hits += brute ? 1 : 0;
        if (!mask.may_hit(d)) {
            ++culled;
            ASSERT_FALSE(brute) << "ray " << r << " cleared by the mask hits a disc";
        }
    }
    EXPECT_GE(hits, rays / 2);
    EXPECT_GT(culled, rays / 5) << "the mask should clear the directions between the clusters";
    // A ball that reaches into the cloud can hit in any direction: no culling.
    EXPECT_TRUE(grid.direction_mask(centres[0], 0.3f).all);
}

// A source camera at the origin looking along -x (towards the wall), 64x64, f = 32 px.
FgCamera wall_camera(const Image3& color, const ImageF& mask, int levels) {
    FgCamera c;
    c.present = true;
    c.width = color.width;
    c.height = color.height;
    c.fx = c.fy = 32.0f;
    c.cx = c.cy = 32.0f;
    // camera x = world -y ... camera z (forward) = world -x, camera y (down) = world -z.
    glm::mat4 world_from_camera(glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, -1, 0),
                                glm::vec4(-1, 0, 0, 0), glm::vec4(0, 0, 0, 1));
    c.camera_from_world = glm::inverse(world_from_camera);
    build_foreground_pyramid(color, mask, levels, c.pyramid);
    return c;
}

// A 64 x 64 source camera at the origin looking along +x (camera x = world -y, y = world -z), seeing
// one colour everywhere in its mask, 3 pyramid layers.
FgCamera forward_camera(const glm::vec3& colour, float focal_px) {
    FgCamera c;
    c.present = true;
    c.width = c.height = 64;
    c.fx = c.fy = focal_px;
    c.cx = c.cy = 32.0f;
    glm::mat4 wfc(glm::vec4(0, -1, 0, 0), glm::vec4(0, 0, -1, 0), glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, 0, 1));
    c.camera_from_world = glm::inverse(wfc);
    build_foreground_pyramid(Image3(64, 64, colour), ImageF(64, 64, 1.0f), 3, c.pyramid);
    return c;
}

TEST(Tracer, ForegroundRadianceComesFromTheSourceCameraAndCompositesByWeight) {
    StaticScene scene = mirror_scene(0.0f);
    Foreground fg = disc_wall(0.01f, 1.5f);
    Image3 color(64, 64, glm::vec3(0.2f, 0.8f, 0.1f));
    ImageF mask(64, 64, 1.0f);
    fg.cameras[0] = wall_camera(color, mask, 4);
    TraceOptions opt;
    opt.fg_radiance_scale = 2.0f;
    ViewCamera cam = side_view(32);
    HitBuffer hits;
    hit_points_sphere(cam, {0, 0, 0}, 0.5f, 0, hits);
    ViewBuffers v;
    trace_foreground(hits, scene, fg, opt, v);
    shade_static(hits, scene, opt, v);
    composite_view(hits, scene, opt, v);
    // The centre pixel looks straight back along -x... its reflection goes to +x and misses.
    // A pixel near the rim reflects towards -x and sees the wall.
    int seen = 0;
    for (size_t i = 0; i < hits.valid.size(); ++i) {
        if (!hits.valid[i]) continue;
        glm::vec3 d = hits.reflected[i];
        if (v.phi_w.px[i] > 0.0f) {
            EXPECT_LT(d.x, 0.0f);
            EXPECT_NEAR(v.phi_w.px[i], 1.0f, 1e-4f);
            EXPECT_NEAR(v.psi_d.px[i].g, 1.6f, 1e-3f);
            glm::vec3 refl = scene.lut.reflectance(scene.materials[0].f0, hits.n_dot_v[i], 0.0f);
            EXPECT_NEAR(v.psi_f.px[i].g, 1.6f * refl.g, 1e-3f);
            ++seen;
        } else {
            glm::vec3 refl = scene.lut.reflectance(scene.materials[0].f0, hits.n_dot_v[i], 0.0f);
            EXPECT_NEAR(v.psi_f.px[i].r, v.psi_s.px[i].r * refl.r, 1e-5f);
        }
    }
    EXPECT_GT(seen, 10);
}

TEST(Tracer, CompositeRule) {
    glm::vec3 d(1.0f, 2.0f, 3.0f), s(0.5f, 0.25f, 0.0f);
    EXPECT_EQ(composite(d, 1.0f, s), d);
    EXPECT_EQ(composite(d, 0.0f, s), s);
    glm::vec3 h = composite(d, 0.25f, s);
    EXPECT_FLOAT_EQ(h.x, 0.25f * 1.0f + 0.75f * 0.5f);
    EXPECT_FLOAT_EQ(h.z, 0.75f);
}

TEST(Tracer, RoughnessSelectsThePyramidLayer) {
    // Mirror -> layer 0; the footprint of the lobe grows with roughness and distance and the
    // chosen layer's Kawase sigma matches it.
    EXPECT_EQ(layer_for_collision(0.0f, 2.0f, 2.0f, 500.0f, 6), 0.0f);
    float prev = 0.0f;
    for (float r = 0.05f; r <= 1.0f; r += 0.05f) {
        float l = layer_for_collision(r, 1.0f, 2.0f, 500.0f, 8);
        EXPECT_GE(l, prev);
        prev = l;
    }
    EXPECT_GT(layer_for_collision(0.5f, 2.0f, 2.0f, 500.0f, 8),
              layer_for_collision(0.5f, 0.5f, 2.0f, 500.0f, 8));
    // roughness 0.2: alpha 0.04 rad, at t = 1 m and z = 2 m with f = 100 px: sigma 2 px.
    float l = layer_for_collision(0.2f, 1.0f, 2.0f, 100.0f, 8);
    int lo = int(l);
    EXPECT_LE(kawase_sigma(lo), 2.0f + 1e-4f);
    EXPECT_GE(kawase_sigma(lo + 1), 2.0f - 1e-4f);

    // End to end: a striped source image; a rough material reads the blurred layer, so the
    // colour at the collision is the layer's value, not the sharp one.
    Image3 color(64, 64);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) color.at(x, y) = glm::vec3((x / 2) % 2 ? 1.0f : 0.0f);
    ImageF mask(64, 64, 1.0f);
    Foreground fg = disc_wall(0.01f, 1.5f);
    fg.cameras[0] = wall_camera(color, mask, 6);
    TraceOptions opt;
    glm::vec3 x(-2.0f, 0.1f, 0.05f);
    for (float rough : {0.0f, 0.6f}) {
        float t = 1.5f;
        FgSample s = foreground_radiance(fg, 0, x, -1.0f, t, rough, opt);
        glm::vec3 c = fg.cameras[0].to_camera(x);
        float expect_layer = layer_for_collision(rough, t, c.z, 32.0f, 6);
        FgSample ref = sample_foreground(fg.cameras[0].pyramid, 32.0f * c.x / c.z + 32.0f,
                                         32.0f * c.y / c.z + 32.0f, expect_layer);
        EXPECT_NEAR(s.radiance.r, ref.radiance.r, 1e-5f);
        if (rough > 0.0f) {
            EXPECT_GT(expect_layer, 2.0f);
            EXPECT_NEAR(s.radiance.r, 0.5f, 0.2f);  // stripes of 2 px are averaged away
        }
    }
}

TEST(Tracer, BaselinesAgreeWithOursWithoutForeground) {
    // With no foreground every method sees only the panorama: mcpt at many spp converges to the
    // split-sum result, and ibl's regenerated environment equals the panorama's.
    StaticScene scene = mirror_scene(0.3f, 4);
    ViewCamera cam = side_view(24);
    HitBuffer hits;
    hit_points_sphere(cam, {0, 0, 0}, 0.5f, 0, hits);
    Foreground fg;
    TraceOptions opt;
    opt.spp = 256;
    ViewBuffers ours, mc, ibl;
    trace_foreground(hits, scene, fg, opt, ours);
    shade_static(hits, scene, opt, ours);
    composite_view(hits, scene, opt, ours);
    shade_mcpt(hits, scene, fg, opt, mc);
    BaselineCache cache;
    opt.ibl_env_width = 128;
    build_dynamic_environment(scene, fg, opt, cache);
    shade_ibl(hits, scene, cache, opt, ibl);
    double err_mc = 0, err_ibl = 0;
    int n = 0;
    for (size_t i = 0; i < hits.valid.size(); ++i) {
        if (!hits.valid[i] || hits.n_dot_v[i] < 0.3f) continue;
        err_mc += glm::length(mc.psi_f.px[i] - ours.psi_f.px[i]);
        err_ibl += glm::length(ibl.psi_f.px[i] - ours.psi_f.px[i]);
        ++n;
    }
    ASSERT_GT(n, 50);
    EXPECT_LT(err_mc / n, 0.03);
    EXPECT_LT(err_ibl / n, 0.03);
}

TEST(Tracer, IblEnvironmentEqualsTheWholeMapPrefilteredFrameByFrame) {
    // A patch of wall moving across the view of the object centre, then gone: the map built from
    // S prefiltered once plus the foreground's share must equal the whole map prefiltered, in
    // every level, every frame (float rounding apart), and must recompute only part of it.
    StaticScene scene = mirror_scene(0.0f, 6);
    for (float r : {0.3f, 0.5f, 0.7f, 0.9f}) scene.materials.push_back({glm::vec3(0.9f), r});
    ASSERT_EQ(ibl_levels_read(scene, 6), 0x3fu);  // every level is read
    Image3 color(64, 64, glm::vec3(0.1f, 0.9f, 0.3f));
    ImageF mask(64, 64, 1.0f);
    TraceOptions opt;
    opt.ibl_env_width = 128;
    BaselineCache cache;
    const glm::vec2 corners[] = {{-0.6f, -0.5f}, {-0.2f, -0.3f}, {0.3f, 0.2f}, {0.3f, 0.2f}};
    for (int frame = 0; frame < 5; ++frame) {
        Foreground fg;
        if (frame < 4) {
            for (float y = corners[frame].x; y <= corners[frame].x + 0.4f; y += 0.01f)
                for (float z = corners[frame].y; z <= corners[frame].y + 0.3f; z += 0.01f) {
                    fg.discs.push_back({{-2.0f, y, z}, 0.0075f});
                    fg.sources.push_back({0, glm::vec3(1.0f)});
                }
            fg.grid.build(fg.discs);
            fg.cameras[0] = wall_camera(color, mask, 1);
        }
        build_dynamic_environment(scene, fg, opt, cache);
        EnvPyramid ref = testing::dynamic_environment_reference(scene, fg, opt);
        ASSERT_EQ(cache.dynamic_env().levels.size(), 6u);
        const double diff = testing::max_relative_difference(cache.dynamic_env(), ref);
        if (frame < 4) {
            EXPECT_LT(diff, 2e-6) << "frame " << frame;
            EXPECT_GT(cache.ibl.recomputed_share(), 0.0) << "frame " << frame;
            EXPECT_LT(cache.ibl.recomputed_share(), 0.8) << "frame " << frame;
            // the patch is there: green in the mirror level, looking at it from the centre
            const float yc = corners[frame].x + 0.2f, zc = corners[frame].y + 0.15f;
            const glm::vec3 at = cache.dynamic_env().lookup(glm::normalize(glm::vec3(-2.0f, yc, zc)), 0.0f);
            EXPECT_NEAR(at.g, 0.9f, 1e-3f) << "frame " << frame;
        } else {
            EXPECT_EQ(diff, 0.0);  // nothing but S: its own prefilter, bit for bit
            EXPECT_EQ(cache.ibl.recomputed_share(), 0.0);
        }
    }
}

TEST(Tracer, IblEnvironmentBringsUpToDateOnlyTheLevelsTheMaterialsRead) {
    // Roughness 0.12 of 6 levels reads levels 0 and 1 (f = 0.6); the others keep S's prefilter.
    StaticScene scene = mirror_scene(0.12f, 6);
    EXPECT_EQ(ibl_levels_read(scene, 6), 0x3u);
    Foreground fg = disc_wall(0.01f, 0.5f);
    Image3 color(64, 64, glm::vec3(0.0f, 1.0f, 0.0f));
    ImageF mask(64, 64, 1.0f);
    fg.cameras[0] = wall_camera(color, mask, 1);
    TraceOptions opt;
    opt.ibl_env_width = 64;
    BaselineCache cache;
    build_dynamic_environment(scene, fg, opt, cache);
    EnvPyramid ref = testing::dynamic_environment_reference(scene, fg, opt);
    EnvPyramid without = testing::dynamic_environment_reference(scene, Foreground{}, opt);
    const EnvPyramid& got = cache.dynamic_env();
    for (size_t l = 0; l < 6; ++l) {
        EnvPyramid a, b;
        a.levels = {got.levels[l]};
        b.levels = {l < 2 ? ref.levels[l] : without.levels[l]};
        EXPECT_LT(testing::max_relative_difference(a, b), 2e-6) << "level " << l;
    }
    EXPECT_GT(testing::max_relative_difference(ref, without), 0.1);  // the wall is seen
    HitBuffer hits;
    hit_points_sphere(side_view(32), {0, 0, 0}, 0.5f, 0, hits);
    int covered = 0;
    for (size_t i = 0; i < hits.valid.size(); ++i)
        if (hits.valid[i]) {
            // what the material reads is the whole map's prefilter
            const glm::vec3 a = got.lookup(hits.reflected[i], 0.12f), b = ref.lookup(hits.reflected[i], 0.12f);
            EXPECT_NEAR(a.g, b.g, 1e-5f);
            ++covered;
        }
    EXPECT_GT(covered, 100);
}

TEST(Tracer, IblShadingFromPreparedInputsEqualsTheDirectLookup) {
    StaticScene scene = mirror_scene(0.3f, 6);
    Foreground fg = disc_wall(0.01f, 0.5f);
    Image3 color(64, 64, glm::vec3(0.0f, 1.0f, 0.0f));
    ImageF mask(64, 64, 1.0f);
    fg.cameras[0] = wall_camera(color, mask, 1);
    TraceOptions opt;
    opt.ibl_env_width = 64;
    BaselineCache cache;
    build_dynamic_environment(scene, fg, opt, cache);
    HitBuffer hits;
    hit_points_sphere(side_view(32), {0, 0, 0}, 0.5f, 0, hits);
    ViewBuffers direct, prepared;
    shade_ibl(hits, scene, cache, opt, direct);
    prepare_ibl(hits, scene, cache, opt, prepared);
    shade_ibl(hits, scene, cache, opt, prepared);
    int covered = 0;
    for (size_t i = 0; i < hits.valid.size(); ++i) {
        EXPECT_EQ(direct.psi_f.px[i], prepared.psi_f.px[i]);
        EXPECT_EQ(direct.coverage[i], prepared.coverage[i]);
        covered += hits.valid[i] ? 1 : 0;
    }
    EXPECT_GT(covered, 100);
}

TEST(Tracer, IblBaselineSeesTheForegroundFromTheObjectCentre) {
    StaticScene scene = mirror_scene(0.0f);
    Foreground fg = disc_wall(0.01f, 1.5f);
    Image3 color(64, 64, glm::vec3(0.0f, 1.0f, 0.0f));
    ImageF mask(64, 64, 1.0f);
    fg.cameras[0] = wall_camera(color, mask, 3);
    TraceOptions opt;
    opt.ibl_env_width = 64;
    BaselineCache cache;
    build_dynamic_environment(scene, fg, opt, cache);
    EXPECT_NEAR(cache.dynamic_env().lookup({-1, 0, 0}, 0.0f).g, 1.0f, 1e-3f);
    EXPECT_NEAR(cache.dynamic_env().lookup({-1, 0, 0}, 0.0f).r, 0.0f, 1e-3f);
    EXPECT_NEAR(cache.dynamic_env().lookup({1, 0, 0}, 0.0f).r, 1.0f, 0.02f);  // panorama: 0.5+0.5
}

}  // namespace
}  // namespace holo::rt

namespace holo::rt {
namespace {

TEST(Tracer, SsrtFindsTheReprojectedWallAndMcptTheGrid) {
    // A blue wall of discs between the eye (x = 3) and the sphere, at x = 1.5, seen by a source
    // camera at the origin looking along +x. At 16 spp a near-mirror sees it in the pixels whose
    // reflection goes back to +x, through the reprojected image (ssrt) and the grid (mcpt), and the
    // panorama elsewhere.
    StaticScene scene = mirror_scene(0.05f, 2);
    Foreground fg = disc_wall(0.01f, 1.5f, 1.5f);
    for (auto& s : fg.sources) s.color_linear = glm::vec3(0.0f, 0.0f, 1.0f);
    fg.cameras[0] = forward_camera(glm::vec3(0.0f, 0.0f, 1.0f), 32.0f);
    ViewCamera cam = side_view(24);
    HitBuffer hits;
    hit_points_sphere(cam, {0, 0, 0}, 0.5f, 0, hits);
    TraceOptions opt;
    opt.spp = 16;
    opt.ssrt_width = 512;
    opt.ssrt_steps = 256;
    opt.ssrt_max_distance_m = 4.0f;
    opt.ssrt_thickness_m = 0.1f;
    BaselineCache cache;
    build_ssrt_image(fg, opt, cache);
    size_t filled = 0;
    for (float d : cache.ssrt_distance.px) filled += d > 0.0f;
    EXPECT_GT(filled, 1000u);
    ViewBuffers ss, mc;
    shade_ssrt(hits, scene, cache, opt, ss);
    shade_mcpt(hits, scene, fg, opt, mc);
    int wall = 0, away = 0;
    for (size_t i = 0; i < hits.valid.size(); ++i) {
        if (!hits.valid[i]) continue;
        glm::vec3 r = hits.reflected[i];
        glm::vec3 o = hits.position[i];
        float t = r.x > 0.05f ? (1.5f - o.x) / r.x : -1.0f;
        glm::vec3 q = o + r * t;
        if (t > 0 && std::abs(q.y) < 1.0f && std::abs(q.z) < 1.0f) {
            // The panorama along +x is (1, 0.5, 0.5): blue over red means the wall was found.
            EXPECT_GT(mc.psi_f.px[i].b, 2.0f * mc.psi_f.px[i].r) << i;
            EXPECT_GT(ss.psi_f.px[i].b, 1.5f * ss.psi_f.px[i].r) << i;
            ++wall;
        } else if (r.x < -0.5f) {
            // Away from the wall only the panorama, reflected by a near-mirror.
            glm::vec3 expect = analytic_env(r) * ggx::fresnel_schlick(scene.materials[0].f0, hits.n_dot_v[i]);
            for (int ch = 0; ch < 3; ++ch) {
                EXPECT_NEAR(mc.psi_f.px[i][ch], expect[ch], 0.1f * expect[ch] + 0.02f) << i;
                EXPECT_NEAR(ss.psi_f.px[i][ch], expect[ch], 0.1f * expect[ch] + 0.02f) << i;
            }
            ++away;
        }
    }
    EXPECT_GT(wall, 10);
    EXPECT_GT(away, 10);
}

}  // namespace
}  // namespace holo::rt

namespace holo::rt {
namespace {

// miss_fallback: a mirror ray that finds no disc from its hit point is cast again from the object
// centre. A green wall at x = 1.5 (between the eye and the sphere) with a square hole in front of
// the sphere: some rays pass through the slot from their hit points,
// while the parallel ray from the sphere's centre, up to 0.5 m off, meets the wall.
TEST(Tracer, MissFallbackCastsAgainFromTheObjectCentre) {
    StaticScene scene = mirror_scene(0.0f);
    Foreground fg;
    const float h = 0.01f;
    for (float y = -1.5f; y <= 1.5f; y += h)
        for (float z = -1.5f; z <= 1.5f; z += h) {
            if (std::abs(y - 0.3f) < 0.04f && std::abs(z) < 0.25f) continue;  // the hole (a slot)
            fg.discs.push_back({{1.5f, y, z}, 0.75f * h});
            fg.sources.push_back({0, glm::vec3(0.0f, 1.0f, 0.0f)});
        }
    fg.grid.build(fg.discs);
    fg.cameras[0] = forward_camera(glm::vec3(0.0f, 1.0f, 0.0f), 16.0f);  // sees the whole wall

    ViewCamera view = side_view(64);
    HitBuffer hits;
    hit_points_sphere(view, {0, 0, 0}, 0.5f, 0, hits);
    TraceOptions on, off;
    on.object_centre = off.object_centre = glm::vec3(0.0f);
    on.miss_fallback = true;
    off.miss_fallback = false;
    ViewBuffers a, b;
    trace_foreground(hits, scene, fg, on, a);
    trace_foreground(hits, scene, fg, off, b);
    int direct = 0, fallback = 0, neither = 0;
    for (size_t i = 0; i < hits.valid.size(); ++i) {
        if (!hits.valid[i]) continue;
        const glm::vec3 d = hits.reflected[i];
        const bool from_hit = bool(fg.grid.intersect(hits.position[i], d, 1e-4f, 1e4f));
        const bool from_centre = bool(fg.grid.intersect(glm::vec3(0.0f), d, 1e-4f, 1e4f));
        if (from_hit) {  // the paper's step 3: unchanged by the fallback
            ++direct;
            EXPECT_GT(b.phi_w.px[i], 0.99f);
            EXPECT_EQ(a.phi_w.px[i], b.phi_w.px[i]);
            EXPECT_EQ(a.psi_d.px[i], b.psi_d.px[i]);
        } else if (from_centre) {
            ++fallback;
            EXPECT_EQ(b.phi_w.px[i], 0.0f);
            EXPECT_GT(a.phi_w.px[i], 0.99f);
            EXPECT_NEAR(a.psi_d.px[i].g, 1.0f, 1e-3f);
        } else {
            ++neither;
            EXPECT_EQ(a.phi_w.px[i], 0.0f);
            EXPECT_EQ(b.phi_w.px[i], 0.0f);
        }
    }
    EXPECT_GT(direct, 10);
    EXPECT_GT(fallback, 3);
    EXPECT_GT(neither, 10);
}

TEST(Tracer, ForegroundInputWritesOnlyTheBoxesAndEqualsTheWholeConversion) {
    // A blob moving and changing size across frames into the same buffers, a frame without
    // foreground, and one touching every border: mask everywhere and colour under the mask equal
    // the conversion of every pixel into fresh buffers.
    const int w = 61, h = 37;  // not a multiple of 8: the word scan's tail
    std::mt19937 rng(11);
    std::vector<uint8_t> rgb(size_t(w) * h * 3), m(size_t(w) * h);
    for (uint8_t& v : rgb) v = uint8_t(rng());
    struct Blob { int x0, x1, y0, y1; };
    const Blob blobs[] = {{10, 20, 5, 15}, {30, 50, 20, 30}, {0, 0, 0, -1}, {0, w - 1, 0, h - 1},
                          {59, 60, 36, 36}, {3, 9, 2, 4}};
    Image3 color;
    ImageF mask;
    MaskBox box;
    for (const Blob& b : blobs) {
        std::fill(m.begin(), m.end(), 0);
        for (int y = b.y0; y <= b.y1; ++y)
            for (int x = b.x0; x <= b.x1; ++x) m[size_t(y) * w + size_t(x)] = (x + y) % 5 ? 255 : 0;
        foreground_input(rgb.data(), size_t(w) * 3, m.data(), size_t(w), w, h, color, mask, box);
        int set = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const size_t i = size_t(y) * w + size_t(x);
                ASSERT_EQ(mask.px[i], m[i] ? 1.0f : 0.0f) << x << "," << y;
                if (!m[i]) continue;
                ++set;
                EXPECT_EQ(color.px[i], glm::vec3(srgb_to_linear(rgb[3 * i]), srgb_to_linear(rgb[3 * i + 1]),
                                                 srgb_to_linear(rgb[3 * i + 2])));
            }
        EXPECT_EQ(box.empty(), set == 0);
    }
}

TEST(Tracer, CoveredPixelsAloneGiveTheBuffersOfTheWholeViewPass) {
    // trace_foreground and composite_view walk the covered pixels only and clear the rest once
    // per fill of psi_r: the same psi_d, w, psi_f and coverage as the pass over every pixel,
    // with the fallback on and off, and after the hits are filled again from another eye into
    // the same buffers (pixels covered before and not now must read 0).
    StaticScene scene = mirror_scene(0.2f);
    Foreground fg;
    const float h = 0.01f;
    for (float y = -1.5f; y <= 1.5f; y += h)
        for (float z = -1.5f; z <= 1.5f; z += h) {
            if (std::abs(y - 0.3f) < 0.04f && std::abs(z) < 0.25f) continue;
            fg.discs.push_back({{1.5f, y, z}, 0.75f * h});
            fg.sources.push_back({0, glm::vec3(0.0f, 1.0f, 0.0f)});
        }
    fg.grid.build(fg.discs);
    fg.cameras[0] = forward_camera(glm::vec3(0.2f, 1.0f, 0.4f), 16.0f);
    const ViewCamera views[2] = {side_view(64),
                                 ViewCamera::look_at({2.0f, 1.5f, 0.8f}, {0.0f, 0.0f, 0.0f}, 25.0f, 64, 64)};
    const float radii[2] = {0.5f, 0.3f};
    for (bool fallback : {true, false}) {
        TraceOptions opt;
        opt.miss_fallback = fallback;
        ViewBuffers now, ref;
        for (int pass = 0; pass < 2; ++pass) {
            HitBuffer hits;
            hit_points_sphere(views[pass], {0, 0, 0}, radii[pass], 0, hits);
            trace_foreground(hits, scene, fg, opt, now);
            shade_static(hits, scene, opt, now);
            composite_view(hits, scene, opt, now);
            testing::trace_foreground_reference(hits, scene, fg, opt, ref);
            shade_static(hits, scene, opt, ref);
            testing::composite_view_reference(hits, scene, opt, ref);
            EXPECT_EQ(now.psi_d.px, ref.psi_d.px) << "pass " << pass;
            EXPECT_EQ(now.phi_w.px, ref.phi_w.px) << "pass " << pass;
            EXPECT_EQ(now.psi_f.px, ref.psi_f.px) << "pass " << pass;
            EXPECT_EQ(now.coverage, ref.coverage) << "pass " << pass;
            int weighted = 0;
            for (float w : now.phi_w.px) weighted += w > 0.0f ? 1 : 0;
            EXPECT_GT(weighted, 10) << "pass " << pass;
        }
    }
}

// The box of the hit points is kept per fill of psi_r and the centre's direction mask per grid:
// over frames of a moving cloud (the grid rebuilt each frame, as the node does) and a refill of
// psi_r from another eye, the buffers equal the previous trace (both computed per view and
// frame) and the pass over every pixel, bit for bit, for two views sharing one grid.
TEST(Tracer, KeptHitBoxAndCentreMaskGiveThePreviousBuffers) {
    StaticScene scene = mirror_scene(0.2f);
    const ViewCamera cams[2] = {side_view(40), ViewCamera::look_at({2.0f, 1.5f, 0.8f}, {0.0f, 0.0f, 0.0f}, 25.0f, 40, 40)};
    TraceOptions opt;
    std::array<ViewBuffers, 2> now, prev, ref;
    std::array<HitBuffer, 2> hits;
    for (int frame = 0; frame < 6; ++frame) {
        if (frame == 0 || frame == 3)
            for (int v = 0; v < 2; ++v) hit_points_sphere(cams[(v + frame / 3) % 2], {0, 0, 0}, 0.5f, 0, hits[size_t(v)]);
        Foreground fg;
        for (float y = -1.0f; y <= 1.0f; y += 0.02f)
            for (float z = -1.2f; z <= 1.2f; z += 0.02f) {
                if (std::abs(y - 0.1f * float(frame)) < 0.1f) continue;  // a gap that moves
                fg.discs.push_back({{1.4f, y, z}, 0.015f});
                fg.sources.push_back({0, glm::vec3(0.2f, 1.0f, 0.4f)});
            }
        fg.grid.build(fg.discs);
        fg.cameras[0] = forward_camera(glm::vec3(0.2f, 1.0f, 0.4f), 16.0f);
        for (int v = 0; v < 2; ++v) {
            trace_foreground(hits[size_t(v)], scene, fg, opt, now[size_t(v)]);
            testing::trace_foreground_previous(hits[size_t(v)], scene, fg, opt, prev[size_t(v)]);
            testing::trace_foreground_reference(hits[size_t(v)], scene, fg, opt, ref[size_t(v)]);
            ASSERT_EQ(now[size_t(v)].psi_d.px, prev[size_t(v)].psi_d.px) << "frame " << frame << " view " << v;
            ASSERT_EQ(now[size_t(v)].phi_w.px, prev[size_t(v)].phi_w.px) << "frame " << frame << " view " << v;
            ASSERT_EQ(now[size_t(v)].psi_d.px, ref[size_t(v)].psi_d.px) << "frame " << frame << " view " << v;
            ASSERT_EQ(now[size_t(v)].phi_w.px, ref[size_t(v)].phi_w.px) << "frame " << frame << " view " << v;
        }
        int weighted = 0;
        for (float w : now[0].phi_w.px) weighted += w > 0.0f ? 1 : 0;
        EXPECT_GT(weighted, 10) << "frame " << frame;
    }
}

// publish: write_view with the covered rows into planes written before from the same generation
// (psi_r unchanged, a new foreground) leaves them as a full write does; after psi_r is filled
// again (another eye), covered_rows is rebuilt, and the full write of the new generation that
// the node does first is what the covered rows then build on. Padded rows are honoured.
TEST(Tracer, WriteViewOfTheCoveredRowsEqualsTheFullWrite) {
    StaticScene scene = mirror_scene(0.2f);
    const ViewCamera views[2] = {side_view(48), ViewCamera::look_at({2.0f, 1.5f, 0.8f}, {0.0f, 0.0f, 0.0f}, 25.0f, 48, 48)};
    TraceOptions opt;
    ViewBuffers b;
    CoveredRows rows;
    const size_t rstep = 48 * 12 + 16, cstep = 48 + 5;
    std::vector<uint8_t> slot_rad(rstep * 48, 0xab), slot_cov(cstep * 48, 0xcd);
    for (int pass = 0; pass < 2; ++pass) {
        HitBuffer hits;
        hit_points_sphere(views[pass], {0, 0, 0}, 0.5f - 0.2f * float(pass), 0, hits);
        for (int frame = 0; frame < 3; ++frame) {
            Foreground fg;
            for (float y = -1.5f; y <= 1.5f; y += 0.02f)
                for (float z = -1.5f + 0.1f * float(frame); z <= 1.0f; z += 0.02f) {
                    fg.discs.push_back({{1.5f, y, z}, 0.015f});
                    fg.sources.push_back({0, glm::vec3(0.0f, 1.0f, 0.0f)});
                }
            fg.grid.build(fg.discs);
            fg.cameras[0] = forward_camera(glm::vec3(0.2f, 1.0f, 0.4f), 16.0f);
            trace_foreground(hits, scene, fg, opt, b);
            if (frame == 0) shade_static(hits, scene, opt, b);
            composite_view(hits, scene, opt, b);
            std::vector<uint8_t> want_rad(slot_rad), want_cov(slot_cov);
            write_view(b, want_rad.data(), rstep, want_cov.data(), cstep, nullptr);
            // The node's rule: a slot that holds this generation gets the covered rows only.
            write_view(b, slot_rad.data(), rstep, slot_cov.data(), cstep, frame == 0 ? nullptr : &covered_rows(b, rows));
            ASSERT_EQ(slot_rad, want_rad) << "pass " << pass << " frame " << frame;
            ASSERT_EQ(slot_cov, want_cov) << "pass " << pass << " frame " << frame;
            if (frame > 0) {
                EXPECT_EQ(rows.generation, b.composite_cleared);
            }
        }
        size_t spanned = 0;
        for (int y = 0; y < 48; ++y) spanned += size_t(std::max(0, rows.x1[size_t(y)] - rows.x0[size_t(y)] + 1));
        EXPECT_GT(spanned, 100u);
        EXPECT_LT(spanned, size_t(48 * 48));
    }
}

// supersample: sample (i, j) of pixel (x, y) lies at (x + (i + 0.5) / n, y + (j + 0.5) / n), so
// the n x n sample rays average to the pixel's own ray; the box filter averages linear radiance
// with uncovered samples black and reports the covered share as coverage.
TEST(Tracer, SupersampledViewsBoxFilterRadianceAndCoverage) {
    ViewCamera v = side_view(8);
    ViewCamera s = v.supersampled(2);
    ASSERT_EQ(s.width, 16);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            glm::vec3 sum(0.0f);
            for (int j = 0; j < 2; ++j)
                for (int i = 0; i < 2; ++i) sum += s.ray_dir(float(2 * x + i) + 0.5f, float(2 * y + j) + 0.5f);
            glm::vec3 mean = glm::normalize(sum);
            glm::vec3 centre = v.ray_dir(float(x) + 0.5f, float(y) + 0.5f);
            EXPECT_GT(glm::dot(mean, centre), 1.0f - 1e-6f);
        }
    ViewBuffers in;
    in.resize(4, 2);
    for (int i = 0; i < 8; ++i) {
        in.psi_f.px[size_t(i)] = glm::vec3(float(i));
        in.coverage[size_t(i)] = i == 5 ? 0 : 255;  // one sample of the left pixel misses
    }
    in.psi_f.px[5] = glm::vec3(0.0f);
    Image3 out;
    std::vector<uint8_t> cov;
    downsample_view(in, 2, out, cov);
    ASSERT_EQ(out.width, 2);
    ASSERT_EQ(out.height, 1);
    EXPECT_FLOAT_EQ(out.px[0].r, (0.0f + 1.0f + 4.0f + 0.0f) / 4.0f);  // samples 0, 1, 4, 5
    EXPECT_FLOAT_EQ(out.px[1].r, (2.0f + 3.0f + 6.0f + 7.0f) / 4.0f);
    EXPECT_EQ(cov[0], 191);  // 3 of 4 covered
    EXPECT_EQ(cov[1], 255);
}

}  // namespace
}  // namespace holo::rt
