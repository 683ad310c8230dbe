// holo-zed2: what the ZED backend sees, for setting up an exhibit.
//
//   holo zed2 list                      cameras on USB: model, serial, USB ports, V4L2 node,
//                                       calibration file found (or where it was looked for)
//   holo zed2 calib FILE [RESOLUTION]   parses an SN<serial>.conf and prints the rectified camera
//
// Exit codes: 0 ok, 1 nothing found / bad file, 2 usage.

#include <cstdio>
#include <string>

#include "shared/cli/common/args.hpp"
#include "shared/zed2/calibration.hpp"
#include "shared/zed2/discovery.hpp"
#include "shared/zed2/stereo.hpp"

using namespace holo::zed2;

namespace {

int list() {
    auto cams = discover("/sys");
    if (!cams) {
        std::fprintf(stderr, "holo-zed2: %s\n", cams.error().message.c_str());
        return 1;
    }
    if (cams->empty()) {
        std::fprintf(stderr, "holo-zed2: %s\n", select_camera(*cams, "").error().message.c_str());
        return 1;
    }
    for (const auto& c : *cams) {
        auto calib = find_calibration_file(c.serial, default_calibration_dirs());
        std::printf("%s serial %s video usb %s%s node %s calibration %s\n", std::string(model_name(c.model)).c_str(),
                    c.serial.empty() ? "?" : c.serial.c_str(), c.video.port_path.c_str(),
                    c.sensors ? (" sensors usb " + c.sensors->port_path).c_str() : " sensors -",
                    c.video_node.empty() ? "-" : c.video_node.c_str(),
                    calib ? calib->c_str() : "missing");
        if (!calib) std::printf("  %s\n", calib.error().message.c_str());
    }
    return 0;
}

int calib(const std::string& path, const std::string& res_name) {
    auto res = parse_resolution(res_name);
    if (!res) {
        std::fprintf(stderr, "holo-zed2: %s\n", res.error().message.c_str());
        return 2;
    }
    auto c = load_calibration(path, *res);
    if (!c) {
        std::fprintf(stderr, "holo-zed2: %s\n", c.error().message.c_str());
        return 1;
    }
    auto r = StereoRectifier::create(*c, 1.0);
    if (!r) {
        std::fprintf(stderr, "holo-zed2: %s\n", r.error().message.c_str());
        return 1;
    }
    auto info = rectified_camera_info(*r);
    std::printf("%s %dx%d baseline %.2f mm; rectified fx %.3f fy %.3f cx %.3f cy %.3f (msgs convention)\n",
                std::string(resolution_name(c->resolution)).c_str(), c->width, c->height, 1000 * r->baseline_m(),
                info.fx, info.fy, info.cx, info.cy);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"What the ZED backend sees, for setting up an exhibit.", "holo zed2"};
    holo::cli::configure(app);
    app.require_subcommand(1);
    auto* list_cmd = holo::cli::add_verb(app, "list", "cameras on USB: model, serial, USB ports, V4L2 node, calibration file");
    std::string file, resolution = "hd";
    auto* calib_cmd = holo::cli::add_verb(app, "calib", "parse an SN<serial>.conf and print the rectified camera");
    calib_cmd->add_option("FILE", file, "the factory calibration file")->required()->type_name("SN<serial>.conf");
    calib_cmd->add_option("RESOLUTION", resolution, "the capture resolution (default hd)")
        ->check(CLI::IsMember({"2k", "fhd", "hd", "vga"}));
    if (auto code = holo::cli::parse(app, argc, argv)) return *code;
    if (*list_cmd) return list();
    return calib(file, resolution);
}
