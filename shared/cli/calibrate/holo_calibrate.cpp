// holo-calibrate: a camera's pose in the MR world frame from views of a ChArUco or chessboard
// target lying at a known world pose, written to configs/calibration/<exhibit>.yaml (the exhibit
// file references it with `calibration:`), then a hot restart of that camera's driver and of the
// point cloud merger so the pose takes effect while the rest of the graph keeps running.
//
//   holo calibrate --exhibit NAME --camera camN --board charuco:7x5:0.04:0.03:DICT_4X4_50
//                  --board-pose x,y,z,rx,ry,rz --intrinsics fx,fy,cx,cy[,k1,k2,p1,p2,k3]
//                  [--out configs/calibration] [--driver NODE] [--override-pose] [--restart NODE]...
//                  [--launch NAME | --socket PATH] [--no-restart] IMAGE...
//
// --board-pose: world_from_board, metres and a Rodrigues vector in radians. --intrinsics in the
// msgs::CameraInfo convention (pixel centre at +0.5), e.g. from the camera driver's CameraInfo.
// The camera driver reads the pose from the calibration file when it opens its camera and puts it
// in every frame's CameraInfo, so the restarts are: the driver of that camera (`camera_driver<N>`
// for camN, the node names of launch/synthetic.yaml and launch/zed2.yaml; --driver NODE names
// another), then `point_cloud_merger` (it starts a new capture epoch for the restarted camera's
// sequence). --restart NODE (repeatable) replaces that list (the driver is then restarted only
// when --driver names it). --override-pose also passes `zed2.world_from_camera:=[16 numbers]` to
// the driver restart (for a zed2 driver configured without an exhibit or calibration file; kept
// by `holo node restart` across later restarts, and below a calibration file's pose).
// --launch NAME / --socket PATH pick the launch when several run.
// The restart runs `holo` from this executable's directory (else from PATH; $HOLO_CLI overrides).
// Exit codes: 0 ok, 2 usage, 1 calibration failed, 3 written but a restart failed.

#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "shared/calib/board_pose.hpp"
#include "shared/cli/common/args.hpp"
#include "shared/process/process.hpp"

namespace {

using namespace holo::calib;

std::vector<double> numbers(const std::string& s) {
    std::vector<double> out;
    size_t at = 0;
    while (at < s.size()) {
        size_t end = s.find(',', at);
        if (end == std::string::npos) end = s.size();
        try {
            out.push_back(std::stod(s.substr(at, end - at)));
        } catch (...) {
            return {};
        }
        at = end + 1;
    }
    return out;
}

int usage(const char* why, FILE* to = stderr) {
    std::fprintf(to,
                 "%s%s%susage: holo calibrate --exhibit NAME --camera camN --board SPEC "
                 "--board-pose x,y,z,rx,ry,rz --intrinsics fx,fy,cx,cy[,k1,k2,p1,p2,k3] [--out DIR] "
                 "[--driver NODE] [--override-pose] [--restart NODE]... [--launch NAME | --socket PATH] "
                 "[--no-restart] IMAGE...\n",
                 why ? "holo-calibrate: " : "", why ? why : "", why ? "\n" : "");
    return 2;
}

// `holo node restart NODE [extra...]` through the dispatcher next to this executable.
int restart_node(const std::string& node, const std::vector<std::string>& extra) {
    char self[PATH_MAX] = {};
    ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    std::string holo = n > 0 ? (std::filesystem::path(std::string(self, static_cast<size_t>(n))).parent_path() / "holo").string()
                             : std::string("holo");
    if (::access(holo.c_str(), X_OK) != 0) holo = "holo";  // fall back to PATH
    if (const char* e = std::getenv("HOLO_CLI"); e && *e) holo = e;  // tests and odd installs
    holo::process::SpawnOptions o;
    o.argv = {holo, "node", "restart", node};
    o.argv.insert(o.argv.end(), extra.begin(), extra.end());
    o.search_path = true;  // a bare "holo" is looked up in PATH
    auto child = holo::process::spawn(o);
    if (!child) {
        std::fprintf(stderr, "holo-calibrate: cannot run '%s node restart %s': %s\n", holo.c_str(), node.c_str(),
                     child.error().message.c_str());
        return 3;
    }
    const holo::process::ExitStatus status = child->wait();
    if (!status.success()) {
        std::fprintf(stderr, "holo-calibrate: 'holo node restart %s' failed (status %d); "
                     "restart it by hand for the new pose to take effect\n", node.c_str(), status.raw);
        return 3;
    }
    return 0;
}

struct Args {
    std::string exhibit, camera, board_spec, board_pose, intrinsics, out_dir = "configs/calibration";
    std::string driver, launch, socket;
    bool restart = true, override_pose = false;
    std::vector<std::string> images, restarts;
};

/// Fills `a` from the command line; an exit code when main should return at once.
std::optional<int> parse_args(int argc, char** argv, Args& a) {
    CLI::App app{"A camera's pose from images of a calibration board, written into the exhibit's calibration "
                 "file; then the nodes that read it are restarted.",
                 "holo calibrate"};
    holo::cli::configure(app);
    app.add_option("IMAGES", a.images, "images of the board seen by the camera")
        ->required()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--exhibit", a.exhibit, "the exhibit (configs/exhibits/NAME.yaml)")->required()->type_name("NAME");
    app.add_option("--camera", a.camera, "the camera (cam0..cam3)")->required()->type_name("camN");
    app.add_option("--board", a.board_spec, "charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT")->required()->type_name("SPEC");
    app.add_option("--board-pose", a.board_pose, "world_from_board: metres and a Rodrigues vector in radians")
        ->required()
        ->type_name("x,y,z,rx,ry,rz");
    app.add_option("--intrinsics", a.intrinsics, "the camera's intrinsics (pixels) and plumb-bob distortion")
        ->required()
        ->type_name("fx,fy,cx,cy[,k1,k2,p1,p2,k3]");
    app.add_option("--out", a.out_dir, "where <exhibit>.yaml is written (default configs/calibration)")->type_name("DIR");
    app.add_option("--driver", a.driver, "the camera's driver node (default camera_driver<N> for camN)")
        ->type_name("NODE");
    app.add_flag("--override-pose", a.override_pose,
                 "also pass zed2.world_from_camera:=[16 numbers] to the driver's restart");
    app.add_option("--restart", a.restarts, "a node to restart after writing (repeatable; replaces the default list)")
        ->type_name("NODE")
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--launch", a.launch, "the running launch of this name")->type_name("NAME");
    app.add_option("--socket", a.socket, "the launch's control socket")->type_name("PATH");
    bool no_restart = false;
    app.add_flag("--no-restart", no_restart, "write the calibration, restart nothing");
    if (auto code = holo::cli::parse(app, argc, argv)) return code;
    a.restart = !no_restart;
    return std::nullopt;
}

/// The camera's pose from the images, written to <out>/<exhibit>.yaml; an exit code on failure.
std::variant<CameraCalibration, int> calibrate(const Args& a) {
    auto board = parse_board(a.board_spec);
    if (!board) return usage(board.error().message.c_str());
    auto bp = numbers(a.board_pose);
    if (bp.size() != 6) return usage("--board-pose needs 6 numbers x,y,z,rx,ry,rz");
    auto kv = numbers(a.intrinsics);
    if (kv.size() != 4 && kv.size() != 9) return usage("--intrinsics needs 4 or 9 numbers");
    Intrinsics k{kv[0], kv[1], kv[2], kv[3], {}};
    if (kv.size() == 9) k.distortion.assign(kv.begin() + 4, kv.end());
    std::vector<cv::Mat> views;
    for (const auto& p : a.images) {
        cv::Mat m = cv::imread(p, cv::IMREAD_GRAYSCALE);
        if (m.empty()) {
            std::fprintf(stderr, "holo-calibrate: cannot read image %s\n", p.c_str());
            return 1;
        }
        views.push_back(m);
    }
    auto est = estimate_board_pose(*board, views, k);
    if (!est) {
        std::fprintf(stderr, "holo-calibrate: %s\n", est.error().message.c_str());
        return 1;
    }
    const Pose wfb = make_pose({bp[0], bp[1], bp[2]}, {bp[3], bp[4], bp[5]});
    CameraCalibration cal{a.camera, world_from_camera(wfb, est->camera_from_board), est->rms_px, est->corners,
                          est->views_used, board->str()};
    std::error_code ec;
    std::filesystem::create_directories(a.out_dir, ec);
    const std::string path = a.out_dir + "/" + a.exhibit + ".yaml";
    if (auto w = write_calibration(path, a.exhibit, cal); !w) {
        std::fprintf(stderr, "holo-calibrate: %s\n", w.error().message.c_str());
        return 1;
    }
    const auto& t = cal.world_from_camera;
    std::printf("%s: %d corners in %d view(s), rms %.3f px; camera at (%.4f, %.4f, %.4f) m; wrote %s\n",
                a.camera.c_str(), est->corners, est->views_used, est->rms_px, t(0, 3), t(1, 3), t(2, 3),
                path.c_str());
    std::fflush(stdout);  // before the restarts' output
    return cal;
}

/// Restarts the camera's driver (camera_driver<N> for camN unless --driver names it; with an
/// explicit --restart list only when --driver is given) and then the --restart list (default:
/// the merger). 0, or 3 when a restart failed.
int restart_nodes(Args a, const CameraCalibration& cal) {
    std::vector<std::string> where;
    if (!a.launch.empty()) where = {"--launch", a.launch};
    if (!a.socket.empty()) where.insert(where.end(), {"--socket", a.socket});
    if (a.driver.empty() && a.restarts.empty()) {
        const std::string& c = a.camera;
        if (c.size() > 3 && c.rfind("cam", 0) == 0 && c.find_first_not_of("0123456789", 3) == std::string::npos)
            a.driver = "camera_driver" + c.substr(3);
        else
            std::fprintf(stderr, "holo-calibrate: camera '%s' is not camN: not restarting a driver (use --driver)\n",
                         c.c_str());
    }
    int rc = 0;
    if (!a.driver.empty()) {
        std::vector<std::string> extra;
        if (a.override_pose) {
            const auto& t = cal.world_from_camera;
            std::string list = "zed2.world_from_camera:=[";
            for (int col = 0; col < 4; ++col)
                for (int row = 0; row < 4; ++row) list += fmt::format("{}{:.9g}", col + row ? ", " : "", t(row, col));
            list += "]";
            extra.push_back(list);
        }
        extra.insert(extra.end(), where.begin(), where.end());
        if (restart_node(a.driver, extra) != 0) rc = 3;
    }
    if (a.restarts.empty()) a.restarts.push_back("point_cloud_merger");
    for (const auto& n : a.restarts)
        if (restart_node(n, where) != 0) rc = 3;
    return rc;
}

}  // namespace

int main(int argc, char** argv) {
    Args args;
    if (auto code = parse_args(argc, argv, args)) return *code;
    auto cal = calibrate(args);
    if (auto* code = std::get_if<int>(&cal)) return *code;
    return args.restart ? restart_nodes(args, std::get<CameraCalibration>(cal)) : 0;
}
