#pragma once
// reflection_tracer: renders the four HDR pyramid views of the virtual object (paper Section 3,
// steps 3-5) from the merged foreground cloud omega_i, the source cameras' foreground frames (for
// the Kawase pyramids rho_gamma and rho_g) and the prefiltered panorama rho_theta, or with one of
// the baselines of Section 4 (`method`: ibl, ssrt, mcpt). One HdrViews per cloud. The maths is in
// tracer.hpp; all Embree calls are in embree_backend.cpp.

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "msgs/foreground.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/render.hpp"
#include "nodes/reflection_tracer/embree_backend.hpp"
#include "nodes/reflection_tracer/governor.hpp"
#include "nodes/reflection_tracer/scene_setup.hpp"
#include "nodes/reflection_tracer/tracer.hpp"
#include "nodes/reflection_tracer/truth_swap.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class ReflectionTracerNode {
public:
    struct Config {
        rt::SetupOptions setup;
        rt::TraceOptions trace;
        int levels = 6;                  ///< layers of rho_gamma / rho_g (the merger's `levels`)
        float grid_points_per_cell = 8.0f;  ///< docs/perf/reflection.md: fastest walk measured
        bool eye_tracking = false;       ///< read eye0..eye3 and move the views
        float eye_epsilon_m = 0.002f;    ///< eye motion below this keeps psi_r
        int supersample = 1;             ///< psi_r samples per pixel per axis, box-filtered
        float render_scale = 1.0f;       ///< views rendered at this fraction, resampled (governor.hpp)
        double frame_budget_ms = 0;      ///< > 0: the quality governor holds this frame time
        std::string governor_front;      ///< its speed-accuracy front (a file; required with a budget)
        rt::Front front;                 ///< the parsed front
        rt::TruthOptions truth;          ///< holo eval's error budget: stages swapped for truth (off)
        static Result<Config> parse(Params& p);
    };
    static std::vector<PortDecl> ports() {
        return {input<msgs::PointCloud>("cloud"),
                input<msgs::ForegroundFrame>("fg0"), input<msgs::ForegroundFrame>("fg1"),
                input<msgs::ForegroundFrame>("fg2"), input<msgs::ForegroundFrame>("fg3"),
                input<msgs::EyePosition>("eye0"), input<msgs::EyePosition>("eye1"),
                input<msgs::EyePosition>("eye2"), input<msgs::EyePosition>("eye3"),
                output<msgs::HdrViews>("views")};
    }
    ReflectionTracerNode(NodeContext& ctx, const Config& cfg);
    void spin_once();

private:
    /// A received foreground frame, kept as linear colour + mask; its pyramids are built only
    /// when a cloud uses it (most frames of a live camera are never merged).
    struct Pyramid {
        uint64_t seq = 0;
        rt::Image3 color;
        rt::ImageF mask;
        rt::MaskBox box;  ///< where mask may be non-zero
        bool built = false;
        rt::ForegroundPyramid pyramid;
    };
    void read_foreground_frames();
    void read_eyes();
    bool build_foreground(const Received<msgs::PointCloud>& s);
    void render();
    void apply_truth(uint64_t seq);
    void publish(const msgs::Header& header);
    void drop(const char* what, uint64_t seq, const char* why);
    rt::ViewCamera render_view(int k) const;
    void apply_quality(const rt::QualityKnobs& k);
    void govern(double frame_ms);
    int pyramid_levels() const;

    NodeContext& ctx_;
    Config cfg_;
    Subscriber<msgs::PointCloud> cloud_;
    std::array<Subscriber<msgs::ForegroundFrame>, 4> fg_;
    std::array<Subscriber<msgs::EyePosition>, 4> eye_;
    Publisher<msgs::HdrViews> out_;
    rt::Setup setup_;
    bool setup_ok_ = false;
    rt::MeshBvh bvh_;
    std::array<rt::ViewCamera, 4> views_;
    std::array<rt::HitBuffer, 4> hits_;
    std::array<bool, 4> hits_dirty_{true, true, true, true};
    std::array<bool, 4> static_dirty_{true, true, true, true};
    std::array<rt::ViewBuffers, 4> buffers_;
    rt::Image3 down_radiance_;             // publish: one view box-filtered (supersample > 1)
    std::vector<uint8_t> down_coverage_;
    std::array<std::deque<Pyramid>, 4> pyramids_;
    rt::Foreground fg_now_;
    rt::BaselineCache baseline_;
    std::unique_ptr<rt::Governor> governor_;  // only with frame_budget_ms > 0
    rt::Image3 up_radiance_;               // publish: one view resampled (render_scale < 1)
    std::vector<uint8_t> up_coverage_;
    std::unique_ptr<rt::TruthSwap> truth_;  // only with `truth` (truth_swap.hpp)
    // publish: per slot of the views ring (by address), the ViewBuffers::composite_cleared
    // generation of each view whose zeros and coverage the slot's planes hold (0 = none known),
    // so that a slot that holds them gets only the covered pixels' rows (rt::write_view).
    struct SlotViews {
        const void* slot = nullptr;
        std::array<uint64_t, 4> generation{};
    };
    std::vector<SlotViews> slot_views_;
    std::array<rt::CoveredRows, 4> covered_rows_;
    uint64_t frames_ = 0, pyramid_mismatch_ = 0;
    log::Throttle drop_throttle_;
    log::Throttle mismatch_throttle_;
};

}  // namespace holo
