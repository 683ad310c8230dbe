#pragma once
// point_cloud_merger: merges the four cameras' filtered foreground frames into the foreground
// point cloud omega_i in the MR world frame (paper Sections 3.2-3.3) and publishes it. It waits
// for every expected camera's frame of the same capture (sync: seq, the same seq; sync: stamp,
// the capture-set policy of stamp_sync.hpp) up to `deadline_ms` after the capture's first frame,
// then merges what is there (late and missing cameras are counted). The maths is in
// cloud_merge.hpp.

#include <array>
#include <optional>
#include <cstdint>
#include <string>
#include <vector>

#include "msgs/foreground.hpp"
#include "msgs/point_cloud.hpp"
#include "nodes/point_cloud_merger/cloud_merge.hpp"
#include "nodes/point_cloud_merger/stamp_sync.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class PointCloudMergerNode {
public:
    struct Config {
        std::vector<int> cameras{0, 1, 2, 3};
        double deadline_ms = 25.0;
        std::string sync = "seq";          ///< seq: same capture seq (lockstep, bags); stamp: stamps within tolerance (live)
        double stamp_tolerance_ms = 20.0;
        double dead_after_ms = 2000.0;     ///< stamp sync: a camera silent this long is not waited for
        merger::MergeOptions merge;
        static Result<Config> parse(Params& p);
    };
    static std::vector<PortDecl> ports() {
        return {input<msgs::ForegroundFrame>("fg0"), input<msgs::ForegroundFrame>("fg1"),
                input<msgs::ForegroundFrame>("fg2"), input<msgs::ForegroundFrame>("fg3"),
                output<msgs::PointCloud>("cloud")};
    }
    PointCloudMergerNode(NodeContext& ctx, const Config& cfg);
    ~PointCloudMergerNode();
    void spin_once();

private:
    struct Stored {
        bool valid = false;
        uint64_t seq = 0;
        int64_t stamp_ns = 0;
        int64_t arrived_ns = 0;
        /// The frame itself, pinned in its ring slot until merged or replaced by the camera's
        /// next frame (at most one slot per camera ring; the rings have readers + 4 slots).
        std::optional<Received<msgs::ForegroundFrame>> sample;
        const std::byte* data() const { return sample->data(); }
    };
    bool take(int camera, const Received<msgs::ForegroundFrame>& s);
    void spin_stamp();
    bool offer_stamp(int camera, const Received<msgs::ForegroundFrame>& s);
    bool try_merge_stamp();
    void merge_and_publish(const std::array<bool, 4>& chosen, uint64_t seq);
    void drop(int camera, uint64_t seq, const char* why);

    NodeContext& ctx_;
    Config cfg_;
    std::array<Subscriber<msgs::ForegroundFrame>, 4> in_;
    Publisher<msgs::PointCloud> out_;
    std::array<bool, 4> expected_{};
    std::array<Stored, 4> stored_;
    merger::StampSync sync_;   ///< stamp sync: the capture-set policy (stamp_sync.hpp)
    std::array<int64_t, 4> last_arrival_{};  ///< stamp sync: when each camera last delivered
    uint64_t members_ = 0;                   ///< stamp sync: camera frames merged, all sets
    uint64_t last_merged_ = 0;
    bool merged_any_ = false;
    uint64_t pending_seq_ = 0;
    int64_t pending_since_ns_ = 0;
    bool pending_ = false;
    /// seq sync: cameras missing when a capture's deadline expired. They are not waited for
    /// again until they deliver a frame, so a stopped camera costs one deadline, not one per capture.
    std::array<bool, 4> absent_{};
    uint64_t late_or_missing_ = 0;
    uint64_t clouds_ = 0;
    std::vector<msgs::CloudPoint> points_;
    log::Throttle drop_throttle_;
    log::Throttle late_throttle_;
};

}  // namespace holo
