#include "shared/scene/ray_scene.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>

namespace holo::scene {

/// Geometry data kept beside Embree for hit processing: positions/normals in the child scene's
/// frame and the mesh-local positions for texture lookup.
struct GeomData {
    std::vector<glm::vec3> child_pos;
    std::vector<glm::vec3> child_nrm;
    const Mesh* local = nullptr;
};

struct RayScene::Impl {
    RTCDevice device = nullptr;
    RTCScene top = nullptr;
    std::vector<RTCScene> children;
    // instance geomID -> (kind, actor index), and per child its geometry data
    struct Inst {
        HitKind kind;
        int actor;
        std::vector<GeomData> geoms;
        RTCGeometry handle;
        glm::mat4 world_from_child{1.0f};
        glm::mat3 normal_matrix{1.0f};
    };
    std::vector<Inst> insts;
    /// Exhibit::emission_scale of each background surface at the scene's time (set_time).
    std::vector<float> background_scale;

    ~Impl() {
        for (RTCScene s : children) rtcReleaseScene(s);
        if (top) rtcReleaseScene(top);
        if (device) rtcReleaseDevice(device);
    }
};

namespace {

RTCScene build_child(RTCDevice dev, const std::vector<const Mesh*>& meshes, const std::vector<glm::mat4>& xf,
                     std::vector<GeomData>& data) {
    RTCScene s = rtcNewScene(dev);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    for (size_t i = 0; i < meshes.size(); ++i) {
        const Mesh& m = *meshes[i];
        GeomData gd;
        gd.local = &m;
        glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(xf[i])));
        for (size_t v = 0; v < m.positions.size(); ++v) {
            gd.child_pos.push_back(glm::vec3(xf[i] * glm::vec4(m.positions[v], 1.0f)));
            gd.child_nrm.push_back(glm::normalize(nm * m.normals[v]));
        }
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), std::max<size_t>(m.positions.size(), 1)));
        for (size_t v = 0; v < gd.child_pos.size(); ++v) {
            vb[3 * v] = gd.child_pos[v].x;
            vb[3 * v + 1] = gd.child_pos[v].y;
            vb[3 * v + 2] = gd.child_pos[v].z;
        }
        auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), m.triangles.size()));
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            ib[3 * t] = m.triangles[t].x;
            ib[3 * t + 1] = m.triangles[t].y;
            ib[3 * t + 2] = m.triangles[t].z;
        }
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(s, g, static_cast<unsigned>(i));
        rtcReleaseGeometry(g);
        data.push_back(std::move(gd));
    }
    rtcCommitScene(s);
    return s;
}

}  // namespace

Result<std::unique_ptr<RayScene>> RayScene::build(const Exhibit& ex, SceneContents contents) {
    std::unique_ptr<RayScene> rs(new RayScene(ex));
    rs->impl_ = std::make_unique<Impl>();
    Impl& im = *rs->impl_;
    im.device = rtcNewDevice(nullptr);
    if (!im.device) return make_error("embree: rtcNewDevice failed (error {})", static_cast<int>(rtcGetDeviceError(nullptr)));
    im.top = rtcNewScene(im.device);
    rtcSetSceneFlags(im.top, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(im.top, RTC_BUILD_QUALITY_LOW);

    auto add_instance = [&](HitKind kind, int actor, const std::vector<const Mesh*>& meshes,
                            const std::vector<glm::mat4>& xf) {
        Impl::Inst inst{kind, actor, {}, nullptr};
        RTCScene child = build_child(im.device, meshes, xf, inst.geoms);
        im.children.push_back(child);
        RTCGeometry g = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, child);
        rtcSetGeometryTimeStepCount(g, 1);
        glm::mat4 id(1.0f);
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &id[0][0]);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(im.top, g, static_cast<unsigned>(im.insts.size()));
        inst.handle = g;
        im.insts.push_back(std::move(inst));
        rtcReleaseGeometry(g);  // the scene holds a reference
    };

    if (contents.background && !ex.background.empty()) {
        std::vector<const Mesh*> meshes;
        std::vector<glm::mat4> xf;
        for (const auto& s : ex.background) {
            meshes.push_back(&s.mesh);
            xf.push_back(s.parent_from_local);
        }
        add_instance(HitKind::kBackground, -1, meshes, xf);
    }
    if (contents.object && !ex.object.parts.empty()) {
        std::vector<const Mesh*> meshes;
        std::vector<glm::mat4> xf;
        for (const auto& p : ex.object.parts) {
            meshes.push_back(&p.mesh);
            xf.push_back(glm::mat4(1.0f));
        }
        add_instance(HitKind::kObject, -1, meshes, xf);
    }
    if (contents.actors) {
        for (size_t a = 0; a < ex.actors.size(); ++a) {
            std::vector<const Mesh*> meshes;
            std::vector<glm::mat4> xf;
            for (const auto& s : ex.actors[a].parts) {
                meshes.push_back(&s.mesh);
                xf.push_back(s.parent_from_local);
            }
            add_instance(HitKind::kActor, static_cast<int>(a), meshes, xf);
        }
    }
    rs->set_time(0.0);
    return rs;
}

RayScene::RayScene(const Exhibit& exhibit) : exhibit_(exhibit) {}
RayScene::~RayScene() = default;

void RayScene::set_time(double t_s) {
    time_s_ = t_s;
    Impl& im = *impl_;
    im.background_scale.resize(exhibit_.background.size());
    for (size_t b = 0; b < exhibit_.background.size(); ++b)
        im.background_scale[b] = exhibit_.emission_scale(static_cast<int>(b), t_s);
    for (auto& inst : im.insts) {
        if (inst.kind != HitKind::kActor) continue;
        inst.world_from_child = exhibit_.actors[inst.actor].world_from_actor(t_s);
        inst.normal_matrix = glm::transpose(glm::inverse(glm::mat3(inst.world_from_child)));
        rtcSetGeometryTransform(inst.handle, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &inst.world_from_child[0][0]);
        rtcCommitGeometry(inst.handle);
    }
    rtcCommitScene(im.top);
}

namespace {

/// Turns an Embree hit record into a Hit (world position, normals, texture point, indices).
void fill_hit(const RayScene::Impl& im, unsigned inst_id, unsigned geom_id, unsigned prim_id, float u, float v,
              float tfar, const glm::vec3& org, const glm::vec3& dir, Hit& hit) {
    const RayScene::Impl::Inst& inst = im.insts[inst_id];
    const GeomData& gd = inst.geoms[geom_id];
    const glm::uvec3 tri = gd.local->triangles[prim_id];
    float w = 1.0f - u - v;
    hit.kind = inst.kind;
    hit.t = tfar;
    hit.position = org + hit.t * dir;
    glm::vec3 p0 = gd.child_pos[tri.x], p1 = gd.child_pos[tri.y], p2 = gd.child_pos[tri.z];
    glm::vec3 ng = glm::cross(p1 - p0, p2 - p0);
    glm::vec3 ns = w * gd.child_nrm[tri.x] + u * gd.child_nrm[tri.y] + v * gd.child_nrm[tri.z];
    if (inst.kind == HitKind::kActor) {
        ng = inst.normal_matrix * ng;
        ns = inst.normal_matrix * ns;
    }
    float lg = glm::length(ng), ls = glm::length(ns);
    hit.geometric_normal = lg > 0.0f ? ng / lg : glm::vec3(0, 0, 1);
    hit.shading_normal = ls > 0.0f ? ns / ls : hit.geometric_normal;
    const auto& lp = gd.local->positions;
    hit.local_point = w * lp[tri.x] + u * lp[tri.y] + v * lp[tri.z];
    if (inst.kind == HitKind::kActor) {
        hit.index = inst.actor;
        hit.part = static_cast<int>(geom_id);
    } else {
        hit.index = static_cast<int>(geom_id);
        hit.part = -1;
    }
}

}  // namespace

bool RayScene::intersect(const glm::vec3& org, const glm::vec3& dir, float t_near, float t_far, Hit& hit) const {
    const Impl& im = *impl_;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = org.x;
    rh.ray.org_y = org.y;
    rh.ray.org_z = org.z;
    rh.ray.dir_x = dir.x;
    rh.ray.dir_y = dir.y;
    rh.ray.dir_z = dir.z;
    rh.ray.tnear = t_near;
    rh.ray.tfar = t_far;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(im.top, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.instID[0] == RTC_INVALID_GEOMETRY_ID) {
        hit.kind = HitKind::kNone;
        return false;
    }
    fill_hit(*impl_, rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar, org, dir, hit);
    return true;
}

void RayScene::intersect16(int n, const glm::vec3& org, const glm::vec3* dir, float t_near, float t_far,
                           Hit* hits) const {
    const Impl& im = *impl_;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int i = 0; i < 16; ++i) {
        valid[i] = i < n ? -1 : 0;
        const glm::vec3& d = dir[i < n ? i : 0];
        rh.ray.org_x[i] = org.x;
        rh.ray.org_y[i] = org.y;
        rh.ray.org_z[i] = org.z;
        rh.ray.dir_x[i] = d.x;
        rh.ray.dir_y[i] = d.y;
        rh.ray.dir_z[i] = d.z;
        rh.ray.tnear[i] = t_near;
        rh.ray.tfar[i] = t_far;
        rh.ray.time[i] = 0.0f;
        rh.ray.mask[i] = 0xFFFFFFFFu;
        rh.ray.id[i] = static_cast<unsigned>(i);
        rh.ray.flags[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, im.top, &ctx, &rh);
    for (int i = 0; i < n; ++i) {
        if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID || rh.hit.instID[0][i] == RTC_INVALID_GEOMETRY_ID) {
            hits[i].kind = HitKind::kNone;
            continue;
        }
        fill_hit(im, rh.hit.instID[0][i], rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                 rh.ray.tfar[i], org, dir[i], hits[i]);
    }
}

glm::vec3 RayScene::emitted(const Hit& hit) const {
    switch (hit.kind) {
        case HitKind::kBackground:
            return impl_->background_scale[hit.index] * exhibit_.background[hit.index].texture.eval(hit.local_point);
        case HitKind::kActor: return exhibit_.actors[hit.index].parts[hit.part].texture.eval(hit.local_point);
        default: return glm::vec3(0.0f);
    }
}

void* RayScene::embree_top() const { return impl_->top; }

const ggx::Material& RayScene::material(const Hit& hit) const { return exhibit_.object.parts[hit.index].material; }

double measure_raw_embree_rays_per_s(const RayScene& scene, const glm::vec3& origin, int rays, int threads) {
    threads = std::max(threads, 1);
    // Directions drawn before timing so only rtcIntersect1 (plus its setup) is measured.
    std::vector<glm::vec3> dirs(static_cast<size_t>(rays));
    std::mt19937 rng(7);
    std::normal_distribution<float> n01;
    for (auto& d : dirs) d = glm::normalize(glm::vec3(n01(rng), n01(rng), n01(rng)) + glm::vec3(0, 0, 1e-6f));
    auto top = static_cast<RTCScene>(scene.embree_top());
    std::vector<std::thread> pool;
    std::vector<int> hits(threads, 0);
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < threads; ++k) {
        pool.emplace_back([&, k] {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            for (int i = k; i < rays; i += threads) {
                RTCRayHit rh{};
                rh.ray.org_x = origin.x;
                rh.ray.org_y = origin.y;
                rh.ray.org_z = origin.z;
                rh.ray.dir_x = dirs[i].x;
                rh.ray.dir_y = dirs[i].y;
                rh.ray.dir_z = dirs[i].z;
                rh.ray.tnear = 0.0f;
                rh.ray.tfar = std::numeric_limits<float>::infinity();
                rh.ray.mask = 0xFFFFFFFFu;
                rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                rtcIntersect1(top, &ctx, &rh);
                hits[k] += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
            }
        });
    }
    for (auto& t : pool) t.join();
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rays / std::max(s, 1e-9);
}

}  // namespace holo::scene
