#include "shared/eval/front_export.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace holo::eval {
namespace {

namespace fs = std::filesystem;

const char* kHeader =
    "exhibit,object,method,knob,value,mse,region_px,frame_ms_mean,frame_ms_median,frame_ms_p95,timed_frames,"
    "delivered,pipeline_fps,views_missed,gate_timeouts,fg_points,steps,tracer_steps,cpu_ms_per_frame\n";

std::string row(const std::string& method, const std::string& knob, const std::string& value, double mse, double cpu,
                const std::string& exhibit = "living_room") {
    return exhibit + ",vase," + method + "," + knob + "," + value + "," + std::to_string(mse) +
           ",100,50,50,60,17,17,3.0,0,0,0,,,cameras=1.0;tracer=" + std::to_string(cpu) + "\n";
}

fs::path write(const std::string& text) {
    const fs::path p = fs::temp_directory_path() / ("front_export_test_" + std::to_string(::getpid()) + ".csv");
    std::ofstream(p) << text;
    return p;
}

FrontExportOptions options() {
    FrontExportOptions o;
    o.exhibit = "living_room";
    o.object = "vase";
    o.method = "ours";
    o.base = {{"render_scale", "1"}, {"supersample", "2"}};
    o.knob_args = {{"render_scale", "render_scale:={value}"},
                   {"render_scale_ss1", "render_scale:={value} supersample:=1"},
                   {"supersample", "supersample:={value}"},
                   {"voxel_m", "voxel_size_m:={value}"}};
    o.source = "test";
    return o;
}

// The front keeps the Pareto points in (CPU ms, MSE), cheapest first, with every governed knob
// (the base's where a row swept another, both where a template sets two), and leaves out rows of
// other methods or exhibits and sweeps of knobs the governor does not move.
TEST(FrontExport, ParetoFrontCheapestFirstWithEveryKnob) {
    const fs::path p = write(std::string(kHeader) + row("ours", "base", "-", 0.077, 62.0) +
                             row("ours", "render_scale_ss1", "0.5", 0.082, 17.6) +
                             row("ours", "supersample", "1", 0.089, 20.0) +           // dominated
                             row("ours", "render_scale", "0.75", 0.0759, 43.0) +
                             row("ours", "supersample", "3", 0.0752, 116.0) +
                             row("ours", "voxel_m", "0.02", 0.01, 5.0) +              // not governed
                             row("ibl", "base", "-", 0.001, 1.0) +                    // other method
                             row("ours", "base", "-", 0.001, 1.0, "kitchen"));        // other exhibit
    auto text = export_front(p, options());
    fs::remove(p);
    ASSERT_TRUE(text.ok()) << text.error().message;
    const std::string& t = *text;
    const size_t a = t.find("{render_scale: 0.5, supersample: 1, frame_ms: 50.000, cpu_ms: 17.60");
    const size_t b = t.find("{render_scale: 0.75, supersample: 2,");
    const size_t c = t.find("{render_scale: 1, supersample: 3,");
    ASSERT_NE(a, std::string::npos) << t;
    ASSERT_NE(b, std::string::npos) << t;
    ASSERT_NE(c, std::string::npos) << t;
    EXPECT_LT(a, b);
    EXPECT_LT(b, c);
    EXPECT_EQ(t.find("cpu_ms: 20.00"), std::string::npos) << "a dominated level is on the front:\n" << t;
    EXPECT_EQ(t.find("cpu_ms: 62.00"), std::string::npos) << "the base is dominated by scale 0.75:\n" << t;
    EXPECT_EQ(t.find("cpu_ms: 5.00"), std::string::npos) << "a merger knob is on the front:\n" << t;
    EXPECT_EQ(t.find("cpu_ms: 1.00"), std::string::npos) << t;
    EXPECT_NE(t.find("exhibit: living_room\nmethod: ours\n"), std::string::npos) << t;
}

TEST(FrontExport, ErrorsNameTheFileAndWhatIsMissing) {
    auto none = export_front("/nonexistent/runs.csv", options());
    ASSERT_FALSE(none.ok());
    EXPECT_NE(none.error().message.find("/nonexistent/runs.csv"), std::string::npos);
    const fs::path p = write("exhibit,object,method,knob,value,mse\n");
    auto cols = export_front(p, options());
    ASSERT_FALSE(cols.ok());
    EXPECT_NE(cols.error().message.find(":1: no column 'frame_ms_median'"), std::string::npos) << cols.error().message;
    std::ofstream(p) << kHeader << row("ibl", "base", "-", 0.1, 10.0);
    auto rows = export_front(p, options());
    fs::remove(p);
    ASSERT_FALSE(rows.ok());
    EXPECT_NE(rows.error().message.find("no scored runs of living_room x vase x ours"), std::string::npos)
        << rows.error().message;
}

}  // namespace
}  // namespace holo::eval
