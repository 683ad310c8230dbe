// The compositor's window under Xvfb (Mesa's software GL): the real holo_compositor binary shows
// the cross layout in a GLFW window and writes the same canvas headless to a PNG; the test
// publishes known views on a ring, takes a screenshot of the window through Xlib (XGetImage) and
// compares it with the PNG pixel by pixel. Needs Xvfb on PATH (Debian: xvfb).

#include <gtest/gtest.h>

#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "msgs/render.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"

namespace fs = std::filesystem;
using namespace holo;

namespace {

constexpr int kView = 64;

/// `args` (argv[0] looked up in PATH) with `extra_env`, stdout and stderr to `log`; stopped
/// (SIGTERM, up to 5 s, then SIGKILL) and reaped when it goes, also when an ASSERT returns early.
process::Child start(const std::vector<std::string>& args, const std::vector<std::string>& extra_env,
                     const fs::path& log) {
    process::SpawnOptions o;
    o.argv = args;
    o.env = extra_env;
    o.search_path = true;
    o.log_to(log);
    auto child = process::spawn(o);
    if (!child) {
        ADD_FAILURE() << child.error().message;
        return {};
    }
    return std::move(*child);
}

Window find_window(Display* d, Window w, const char* name) {
    char* n = nullptr;
    if (XFetchName(d, w, &n) && n) {
        bool match = std::strstr(n, name) != nullptr;
        XFree(n);
        if (match) return w;
    }
    Window root, parent, *kids = nullptr;
    unsigned int count = 0;
    if (!XQueryTree(d, w, &root, &parent, &kids, &count)) return 0;
    Window found = 0;
    for (unsigned int i = 0; i < count && !found; ++i) found = find_window(d, kids[i], name);
    if (kids) XFree(kids);
    return found;
}

bool have_xvfb() {
    for (const char* dir : {"/usr/bin", "/usr/local/bin", "/bin"})
        if (fs::exists(fs::path(dir) / "Xvfb")) return true;
    return false;
}

}  // namespace

TEST(CompositorWindow, ScreenshotOfTheWindowEqualsTheHeadlessOutput) {
    // scripts/setup.sh installs Xvfb: without it this is a broken set-up, not a skip.
    ASSERT_TRUE(have_xvfb()) << "Xvfb not installed (scripts/setup.sh installs xvfb)";
    const fs::path work = fs::temp_directory_path() / ("holo_compositor_window_" + std::to_string(getpid()));
    fs::create_directories(work);
    const int display_no = 90 + int(getpid() % 800);
    const std::string display = ":" + std::to_string(display_no);
    process::Child xvfb = start({"Xvfb", display, "-screen", "0", "640x480x24", "-nolisten", "tcp"}, {}, work / "xvfb.log");
    ASSERT_GT(xvfb.pid(), 0);
    Display* dpy = nullptr;
    for (int i = 0; i < 100 && !dpy; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        dpy = XOpenDisplay(display.c_str());
    }
    ASSERT_NE(dpy, nullptr) << "Xvfb did not come up on " << display;

    const std::string prefix = "h6cw" + std::to_string(getpid());
    const size_t views_bytes = msgs::hdr_views_size(kView, kView);
    ASSERT_TRUE(ring::create_segment(prefix, {"t/views", ring::type_id<msgs::HdrViews>(), views_bytes, 6}).ok());
    ASSERT_TRUE(ring::create_segment(prefix, {"t/display", ring::type_id<msgs::DisplayFrame>(), 1u << 20, 6}).ok());
    for (int i = 0; i < 4; ++i)
        ASSERT_TRUE(ring::create_segment(prefix, {"t/timing" + std::to_string(i), ring::type_id<msgs::NodeTiming>(), 4096, 4}).ok());
    auto writer = ring::TypedWriter<msgs::HdrViews>::open(prefix, "t/views");
    ASSERT_TRUE(writer.ok()) << writer.error().message;

    const fs::path exe = fs::path(HOLO_BINARY_DIR) / "bin/holo_compositor";
    ASSERT_TRUE(fs::exists(exe));
    process::Child comp = start({exe.string(), "--name", "compositor", "--prefix", prefix, "--remap", "views:=t/views",
                        "--remap", "display:=t/display", "--remap", "timing0:=t/timing0", "--remap", "timing1:=t/timing1",
                        "--remap", "timing2:=t/timing2", "--remap", "timing3:=t/timing3", "display:=window",
                        "layout:=cross", "tone_map:=clamp", "output_dir:=" + work.string(), "max_files:=100"},
                       {"DISPLAY=" + display, "LIBGL_ALWAYS_SOFTWARE=1"}, work / "compositor.log");
    ASSERT_GT(comp.pid(), 0);

    // Known views: a distinct gradient per view, so a wrong rotation or mirror shows.
    auto publish = [&](uint64_t seq) {
        msgs::HdrViews* m = writer->acquire();
        if (!m) return;
        msgs::hdr_views_size(kView, kView, m);
        m->header.seq = seq;
        for (int k = 0; k < 4; ++k)
            for (int y = 0; y < kView; ++y) {
                float* row = msgs::plane_row<float>(m, m->views[k], uint32_t(y));
                uint8_t* cov = msgs::plane_row<uint8_t>(m, m->coverage[k], uint32_t(y));
                for (int x = 0; x < kView; ++x) {
                    row[3 * x] = float(x) / kView;
                    row[3 * x + 1] = float(y) / kView;
                    row[3 * x + 2] = 0.25f * float(k);
                    cov[x] = 255;
                }
            }
        writer->commit(views_bytes);
    };
    fs::path png;
    for (int i = 0; i < 100 && png.empty(); ++i) {
        publish(uint64_t(i));
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        for (const auto& e : fs::directory_iterator(work))
            if (e.path().extension() == ".png") png = e.path();
    }
    ASSERT_FALSE(png.empty()) << "no headless output; see " << (work / "compositor.log");
    // Keep the views fresh while the window is found and shot (a stale view gets a red frame).
    std::atomic<bool> feeding{true};
    std::thread feeder([&] {
        for (uint64_t s = 1000; feeding; ++s) {
            publish(s);
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));

    Window win = 0;
    for (int i = 0; i < 50 && !win; ++i) {
        win = find_window(dpy, DefaultRootWindow(dpy), "HoloPyramid");
        if (!win) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ASSERT_NE(win, 0u) << "no window named HoloPyramid on " << display;
    cv::Mat expected = cv::imread(png.string(), cv::IMREAD_COLOR);  // BGR
    ASSERT_EQ(expected.cols, 3 * kView);
    XWindowAttributes attr;
    XGetWindowAttributes(dpy, win, &attr);
    ASSERT_EQ(attr.width, expected.cols);
    ASSERT_EQ(attr.height, expected.rows);
    XImage* shot = XGetImage(dpy, win, 0, 0, unsigned(attr.width), unsigned(attr.height), AllPlanes, ZPixmap);
    feeding = false;
    feeder.join();
    ASSERT_NE(shot, nullptr);
    cv::Mat got(expected.rows, expected.cols, CV_8UC3);
    int worst = 0, lit = 0;
    for (int y = 0; y < expected.rows; ++y)
        for (int x = 0; x < expected.cols; ++x) {
            unsigned long p = XGetPixel(shot, x, y);
            int r = int((p & shot->red_mask) >> 16), g = int((p & shot->green_mask) >> 8), b = int(p & shot->blue_mask);
            cv::Vec3b e = expected.at<cv::Vec3b>(y, x);
            got.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(b), uint8_t(g), uint8_t(r));
            worst = std::max({worst, std::abs(r - e[2]), std::abs(g - e[1]), std::abs(b - e[0])});
            lit += (r + g + b) > 0;
        }
    XDestroyImage(shot);
    cv::imwrite((work / "screenshot.png").string(), got);
    std::printf("window %dx%d, %d lit pixels, worst channel difference %d\n", attr.width, attr.height, lit, worst);
    EXPECT_GT(lit, 4 * kView * kView / 2);
    EXPECT_LE(worst, 1);

    // No more views: after stale_timeout_ms (500) the last good ones stay up, framed in red.
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    XImage* later = XGetImage(dpy, win, 0, 0, unsigned(attr.width), unsigned(attr.height), AllPlanes, ZPixmap);
    ASSERT_NE(later, nullptr);
    // View 0 sits right of centre (canvas 128..191 x 64..127): its outer column is red, its inside
    // still the last picture.
    unsigned long edge = XGetPixel(later, 191, 96), inside = XGetPixel(later, 160, 96);
    cv::Vec3b e_in = expected.at<cv::Vec3b>(96, 160);
    EXPECT_EQ((edge & later->red_mask) >> 16, 255u);
    EXPECT_EQ((edge & later->green_mask) >> 8, 0u);
    EXPECT_EQ(int((inside & later->green_mask) >> 8), int(e_in[1]));
    XDestroyImage(later);
    XCloseDisplay(dpy);
    comp.terminate(std::chrono::seconds(5));
    xvfb.terminate(std::chrono::seconds(5));
    for (const char* t : {"t/views", "t/display", "t/timing0", "t/timing1", "t/timing2", "t/timing3"})
        (void)ring::remove_segment(prefix, t);
    if (!::testing::Test::HasFailure()) fs::remove_all(work);
}
