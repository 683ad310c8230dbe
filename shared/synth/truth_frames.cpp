#include "shared/synth/truth_frames.hpp"

#include "shared/scene/ray_scene.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/renderer.hpp"

namespace holo::synth {

Result<bool> truth_names(const std::string& list, const std::string& stage) {
    static const char* const kStages[] = {"mask", "depth", "cloud", "radiance", "static", "psi_r"};
    bool found = false;
    size_t at = 0;
    while (at <= list.size()) {
        size_t end = list.find(',', at);
        if (end == std::string::npos) end = list.size();
        std::string name = list.substr(at, end - at);
        const size_t a = name.find_first_not_of(" \t"), b = name.find_last_not_of(" \t");
        name = a == std::string::npos ? "" : name.substr(a, b - a + 1);
        if (!name.empty()) {
            bool known = false;
            for (const char* k : kStages) known |= name == k;
            if (!known)
                return make_error("unknown stage '{}' (allowed: mask, depth, cloud, radiance, static, psi_r)", name);
            found |= name == stage;
        }
        at = end + 1;
    }
    return found;
}

TruthFrames::~TruthFrames() = default;

Result<std::unique_ptr<TruthFrames>> TruthFrames::create(const Options& opt) {
    auto ex = scene::load_exhibit(opt.exhibit);
    if (!ex) return ex.error();
    std::unique_ptr<TruthFrames> t(new TruthFrames());
    t->opt_ = opt;
    t->exhibit_ = std::make_unique<scene::Exhibit>(std::move(ex).value());
    auto live = camera_scene(*t->exhibit_);
    if (!live) return live.error();
    auto still = background_scene(*t->exhibit_);
    if (!still) return still.error();
    t->live_ = std::move(live).value();
    t->static_ = std::move(still).value();
    return t;
}

int TruthFrames::frame_of(uint64_t seq) const {
    if (seq < uint64_t(opt_.background_frames)) return -1;
    return opt_.start_frame + int(seq - uint64_t(opt_.background_frames));
}

void TruthFrames::render(uint64_t seq, bool background, const msgs::CameraInfo& info, cv::Mat& mask, cv::Mat& depth) {
    const int frame = background ? -1 : frame_of(seq);
    scene::RayScene& rs = frame < 0 ? *static_ : *live_;
    // The background's lighting follows the timeline too (lighting_steps): gamma_s is captured at 0.
    rs.set_time(frame < 0 ? 0.0 : exhibit_->timeline.frame_time(frame));
    RgbdImage img;
    render_camera(rs, info, img, 1, opt_.threads);
    mask = cv::Mat(img.kind.size(), CV_8UC1);
    for (int v = 0; v < mask.rows; ++v) {
        const uint8_t* k = img.kind.ptr<uint8_t>(v);
        uint8_t* m = mask.ptr<uint8_t>(v);
        for (int u = 0; u < mask.cols; ++u) m[u] = k[u] == uint8_t(scene::HitKind::kActor) ? 255 : 0;
    }
    depth = img.depth;
}

}  // namespace holo::synth
