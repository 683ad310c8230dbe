#pragma once
// compositor: tone-maps the four HDR views and lays them out for the exhibit's display: the cross
// layout of one screen under the pyramid, or the paper's four monitors. Shows the result in a
// GLFW window (or fullscreen, or one window per monitor), writes PNG/EXR files headless, and
// publishes every display image as a DisplayFrame. It never waits for a late view: the last good
// one stays on screen and is marked stale after `stale_timeout_ms`. The maths is in
// display_kernels.hpp, the window in display_window.hpp.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "msgs/render.hpp"
#include "nodes/compositor/display_kernels.hpp"
#include "nodes/compositor/display_window.hpp"
#include "nodes/compositor/graph_health.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class CompositorNode {
public:
    struct Config {
        std::string layout = "cross";       ///< cross | four_monitor
        int canvas_px = 0;                  ///< cross: canvas side (0 = 3 x view)
        int distance_px = 0;                ///< cross: view centre from canvas centre (0 = view size)
        std::array<compositor::IMat2, 4> monitor_transforms{};
        float exposure = 1.0f;
        compositor::ToneOperator tone = compositor::ToneOperator::kAces;
        std::string display = "headless";   ///< headless | window | fullscreen | per_monitor
        int monitor = 0;
        std::string output_dir;             ///< "" = no files
        int write_every = 1;
        int max_files = 0;                  ///< 0 = unlimited
        bool write_exr = false;
        double stale_timeout_ms = 500.0;
        bool overlay = false;
        static Result<Config> parse(Params& p);
    };
    static std::vector<PortDecl> ports() {
        return {input<msgs::HdrViews>("views"), input<msgs::NodeTiming>("timing0"),
                input<msgs::NodeTiming>("timing1"), input<msgs::NodeTiming>("timing2"),
                input<msgs::NodeTiming>("timing3"), output<msgs::DisplayFrame>("display")};
    }
    CompositorNode(NodeContext& ctx, const Config& cfg);
    void spin_once();

private:
    bool take(const Received<msgs::HdrViews>& s);
    void compose_and_emit(const Received<msgs::HdrViews>* views);  // nullptr: no new views
    void draw_overlay(uint8_t* canvas);
    void refresh_health();  ///< overlay on: the graph's health every 500 ms (graph_health.hpp)
    void write_files(uint64_t seq, const uint8_t* canvas, const Received<msgs::HdrViews>& views);

    NodeContext& ctx_;
    Config cfg_;
    Subscriber<msgs::HdrViews> in_;
    std::array<Subscriber<msgs::NodeTiming>, 4> timing_in_;
    Publisher<msgs::DisplayFrame> out_;
    std::unique_ptr<compositor::DisplayWindow> window_;
    compositor::Layout layout_;
    int view_w_ = 0, view_h_ = 0;
    std::array<std::vector<glm::vec3>, 4> last_;   ///< the last good view k (kept with the overlay on)
    std::array<int64_t, 4> last_ns_{};
    msgs::Header last_header_{};
    bool have_views_ = false;
    uint32_t stale_mask_ = 0;
    std::vector<uint8_t> canvas_;  ///< the canvas when it does not fit a display slot or none is free
    std::vector<const uint8_t*> clean_;  ///< canvases (slots, canvas_) cleared outside the views for layout_
    /// Per canvas (slot or canvas_), what the last compose left in its views' regions, so that the
    /// next compose into it writes only the pixels that change (compositor::CanvasSpans).
    std::vector<std::pair<const uint8_t*, compositor::CanvasSpans>> spans_;
    const uint8_t* shown_ = nullptr;     ///< the last canvas composed
    std::array<msgs::NodeTiming, 4> timings_{};
    double fps_ = 0.0;
    int64_t prev_arrival_ns_ = 0;
    double latency_ms_ = 0.0;
    uint64_t frames_ = 0, files_ = 0;
    int64_t last_present_ns_ = 0;
    std::vector<std::string> health_;  ///< the overlay's lines about other nodes (compositor::health_lines)
    int64_t health_at_ns_ = 0;
    bool health_changed_ = false;      ///< health_ changed since the canvas was composed
    log::Throttle drop_throttle_;
    log::Throttle file_throttle_;
};

}  // namespace holo
