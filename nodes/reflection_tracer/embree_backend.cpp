#include "nodes/reflection_tracer/embree_backend.hpp"

#include <embree3/rtcore.h>

#include <cfloat>
#include <algorithm>
#include <string>

#include "nodes/reflection_tracer/parallel.hpp"
#include "shared/core/check.hpp"

namespace holo::rt {

namespace {
int g_threads = 2;
// One device per process: Embree's device owns its thread pool.
RTCDevice shared_device() {
    static RTCDevice dev = [] {
        std::string cfg = "threads=" + std::to_string(g_threads);
        RTCDevice d = rtcNewDevice(cfg.c_str());
        HOLO_CHECK(d != nullptr, "rtcNewDevice failed: error %d", int(rtcGetDeviceError(nullptr)));
        return d;
    }();
    return dev;
}

}  // namespace

void set_embree_threads(int threads) { g_threads = std::max(threads, 1); }

namespace {
RTCRayHit make_ray(const glm::vec3& o, const glm::vec3& d, float t_min, float t_max) {
    RTCRayHit rh{};
    rh.ray.org_x = o.x; rh.ray.org_y = o.y; rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
    rh.ray.tnear = t_min;
    rh.ray.tfar = t_max;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    return rh;
}
}  // namespace

struct MeshBvh::Impl {
    RTCScene scene = nullptr;
    Mesh mesh;
    ~Impl() { if (scene) rtcReleaseScene(scene); }
};

MeshBvh::MeshBvh() : impl_(std::make_unique<Impl>()) {}
MeshBvh::~MeshBvh() = default;
bool MeshBvh::empty() const { return impl_->scene == nullptr; }

void MeshBvh::build(const Mesh& mesh) {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    impl_->scene = nullptr;
    impl_->mesh = mesh;
    if (mesh.triangles.empty()) return;
    RTCDevice dev = shared_device();
    RTCScene scene = rtcNewScene(dev);
    RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
        RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        v[3 * i] = mesh.positions[i].x; v[3 * i + 1] = mesh.positions[i].y;
        v[3 * i + 2] = mesh.positions[i].z;
    }
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
        RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
        ix[3 * i] = mesh.triangles[i].x; ix[3 * i + 1] = mesh.triangles[i].y;
        ix[3 * i + 2] = mesh.triangles[i].z;
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    impl_->scene = scene;
}

void MeshBvh::hit_points(const ViewCamera& cam, HitBuffer& out, int threads) const {
    out.resize(cam.width, cam.height);
    if (!impl_->scene) return;
    const Mesh& m = impl_->mesh;
    const bool smooth = m.normals.size() == m.positions.size();
    parallel_for(cam.height, threads, [&](int y) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        for (int x = 0; x < cam.width; ++x) {
            glm::vec3 d = cam.ray_dir(float(x) + 0.5f, float(y) + 0.5f);
            RTCRayHit rh = make_ray(cam.eye, d, 0.0f, FLT_MAX);
            rtcIntersect1(impl_->scene, &ctx, &rh);
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
            const glm::uvec3 tri = m.triangles[rh.hit.primID];
            glm::vec3 n;
            if (smooth) {
                float bu = rh.hit.u, bv = rh.hit.v;
                n = m.normals[tri.x] * (1.0f - bu - bv) + m.normals[tri.y] * bu +
                    m.normals[tri.z] * bv;
            } else {
                n = glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
            }
            n = glm::normalize(n);
            uint16_t mat = m.material_of_triangle.empty() ? 0 : m.material_of_triangle[rh.hit.primID];
            out.set(size_t(y) * size_t(cam.width) + size_t(x), cam.eye + d * rh.ray.tfar, n, d, mat);
        }
    });
}

struct DiscBvh::Impl {
    RTCScene scene = nullptr;
    ~Impl() { if (scene) rtcReleaseScene(scene); }
};

DiscBvh::DiscBvh() : impl_(std::make_unique<Impl>()) {}
DiscBvh::~DiscBvh() = default;

void DiscBvh::build(std::span<const Disc> discs, BuildQuality quality) {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    impl_->scene = nullptr;
    if (discs.empty()) return;
    RTCDevice dev = shared_device();
    RTCScene scene = rtcNewScene(dev);
    RTCBuildQuality q = quality == BuildQuality::kLow ? RTC_BUILD_QUALITY_LOW
                      : quality == BuildQuality::kMedium ? RTC_BUILD_QUALITY_MEDIUM
                                                         : RTC_BUILD_QUALITY_HIGH;
    rtcSetSceneBuildQuality(scene, q);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
    RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_DISC_POINT);
    rtcSetGeometryBuildQuality(geom, q);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
        RTC_FORMAT_FLOAT4, 4 * sizeof(float), discs.size()));
    for (size_t i = 0; i < discs.size(); ++i) {
        v[4 * i] = discs[i].p.x; v[4 * i + 1] = discs[i].p.y; v[4 * i + 2] = discs[i].p.z;
        v[4 * i + 3] = discs[i].radius;
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    impl_->scene = scene;
}

GridHit DiscBvh::intersect(const glm::vec3& o, const glm::vec3& d, float t_min,
                           float t_max) const {
    GridHit h;
    if (!impl_->scene) return h;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = make_ray(o, d, t_min, t_max);
    rtcIntersect1(impl_->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.index = rh.hit.primID;
    h.t = rh.ray.tfar;
    return h;
}

}  // namespace holo::rt
