#include "nodes/reflection_tracer/truth_swap.hpp"

#include <algorithm>

#include "nodes/reflection_tracer/parallel.hpp"
#include "shared/core/hash.hpp"
#include "shared/core/strings.hpp"
#include "shared/pathtracer/pathtracer.hpp"
#include "shared/scene/ray_scene.hpp"
#include "shared/scene/scene.hpp"

namespace holo::rt {

Result<TruthStages> parse_truth_stages(const std::string& list) {
    TruthStages s;
    for (const std::string& raw : strings::split(list, ',')) {
        const size_t a = raw.find_first_not_of(" \t"), b = raw.find_last_not_of(" \t");
        if (a == std::string::npos) continue;
        const std::string name = raw.substr(a, b - a + 1);
        if (name == "radiance") s.radiance = true;
        else if (name == "static") s.statics = true;
        else if (name == "psi_r") s.psi_r = true;
        else if (name != "mask" && name != "depth" && name != "cloud")
            return make_error("unknown stage '{}' (allowed: mask, depth, cloud, radiance, static, psi_r)", name);
    }
    return s;
}

TruthSwap::~TruthSwap() = default;

Result<std::unique_ptr<TruthSwap>> TruthSwap::create(const TruthOptions& opt) {
    auto ex = scene::load_exhibit(opt.exhibit);
    if (!ex) return ex.error();
    std::unique_ptr<TruthSwap> t(new TruthSwap());
    t->opt_ = opt;
    t->exhibit_ = std::make_unique<scene::Exhibit>(std::move(ex).value());
    if (opt.view_size > 0) t->exhibit_->views.width = t->exhibit_->views.height = uint32_t(opt.view_size);
    auto rs = scene::RayScene::build(*t->exhibit_, {});  // background, actors and the object
    if (!rs) return rs.error();
    t->scene_ = std::move(rs).value();
    return t;
}

bool TruthSwap::begin_frame(uint64_t seq) {
    if (seq < uint64_t(opt_.background_frames)) return false;
    const int frame = opt_.start_frame + int(seq - uint64_t(opt_.background_frames));
    if (!opt_.frames.empty() && std::find(opt_.frames.begin(), opt_.frames.end(), frame) == opt_.frames.end())
        return false;
    scene_->set_time(exhibit_->timeline.frame_time(frame));
    return true;
}

void TruthSwap::apply(int view, uint64_t seq, const ViewCamera& cam, const HitBuffer& hits, const StaticScene& sc,
                      int n, ViewBuffers& out, const std::function<void()>& tick) const {
    const TruthStages& st = opt_.stages;
    const bool all = st.radiance && st.statics && st.psi_r;
    const int spp = std::max(1, (opt_.spp + n * n / 2) / (n * n));
    pathtracer::Options po;
    po.max_bounces = opt_.bounces;
    const uint64_t key0 = splitmix(opt_.seed ^ splitmix(seq * 4 + uint64_t(view) + 1));
    const int w = hits.width, block = 8;
    for (int y0 = 0; y0 < hits.height; y0 += block) {
        const int rows = std::min(block, hits.height - y0);
        parallel_for(rows, opt_.threads, [&](int dy) {
            const int y = y0 + dy;
            for (int x = 0; x < w; ++x) {
                const size_t i = size_t(y) * size_t(w) + size_t(x);
                const bool valid = hits.valid[i] != 0;
                // Without psi_r's swap the paths leave through the sample's centre, i.e. exactly
                // where ours' psi_r sample is; a sample that missed the object stays black.
                if (!valid && !(st.psi_r && (all || st.radiance))) continue;
                pathtracer::JitterRay ray = [&](float jx, float jy) {
                    return st.psi_r ? cam.ray_dir(float(x) + jx, float(y) + jy)
                                    : cam.ray_dir(float(x) + 0.5f, float(y) + 0.5f);
                };
                pathtracer::SplitRadiance s;
                pathtracer::trace_split(*scene_, cam.eye, ray, spp, key0 + i, po, s);
                const double inv = 1.0 / double(s.samples);
                const glm::vec3 actors(s.actors * inv), room(s.room * inv);
                const double wsum = s.actor_weight + s.room_weight;
                const float true_w = wsum > 0.0 ? float(s.actor_weight / wsum) : 0.0f;
                // Ours' terms at the sample's centre, over the share of the cell the object covers.
                const float cov = st.psi_r ? float(s.on_object * inv) : 1.0f;
                glm::vec3 refl(0.0f);
                if (valid) {
                    const ggx::Material& m = sc.materials[std::min<size_t>(hits.material[i], sc.materials.size() - 1)];
                    refl = out.reflectance_ready ? out.reflectance.px[i]
                                                 : sc.lut.reflectance(m.f0, hits.n_dot_v[i], m.roughness);
                }
                float wgt = valid ? out.phi_w.px[i] : 0.0f;
                glm::vec3 d = valid ? out.psi_d.px[i] * wgt * refl * cov : glm::vec3(0.0f);
                if (st.radiance) {
                    d = actors;
                    wgt = true_w;
                }
                glm::vec3 s_term = valid ? out.psi_s.px[i] * (1.0f - wgt) * refl * cov : glm::vec3(0.0f);
                if (st.statics && s.room_weight > 0.0)
                    s_term = room * ((1.0f - wgt) / std::max(1.0f - true_w, 1e-6f));
                out.psi_f.px[i] = d + s_term;
            }
        }, 1);
        if (tick) tick();
    }
}

}  // namespace holo::rt
