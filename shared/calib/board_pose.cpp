#include "shared/calib/board_pose.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "shared/core/atomic_file.hpp"

namespace holo::calib {

namespace {

const std::map<std::string, int>& dictionaries() {
    static const std::map<std::string, int> d = {
        {"DICT_4X4_50", cv::aruco::DICT_4X4_50},   {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
        {"DICT_5X5_50", cv::aruco::DICT_5X5_50},   {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
        {"DICT_6X6_50", cv::aruco::DICT_6X6_50},   {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    };
    return d;
}

cv::Ptr<cv::aruco::CharucoBoard> make_charuco(const BoardSpec& b) {
    auto dict = cv::aruco::getPredefinedDictionary(dictionaries().at(b.dictionary));
    return cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y, static_cast<float>(b.square_m),
                                           static_cast<float>(b.marker_m), dict);
}

std::vector<cv::Point3f> chessboard_points(const BoardSpec& b) {
    std::vector<cv::Point3f> p;
    for (int y = 0; y < b.squares_y; ++y)
        for (int x = 0; x < b.squares_x; ++x)
            p.emplace_back(static_cast<float>((x + 1) * b.square_m), static_cast<float>((y + 1) * b.square_m), 0.f);
    return p;
}

// Board corners seen in one view, with their board coordinates.
// `kcv` null: ChArUco corners are interpolated by local homographies instead of a pose.
void detect(const BoardSpec& b, const cv::Mat& view, const cv::Matx33d* kcv, const std::vector<double>& dist,
            std::vector<cv::Point3f>& obj, std::vector<cv::Point2f>& img) {
    cv::Mat grey;
    if (view.channels() == 3) cv::cvtColor(view, grey, cv::COLOR_BGR2GRAY);
    else grey = view;
    if (b.kind == BoardSpec::Kind::kChessboard) {
        std::vector<cv::Point2f> corners;
        const cv::Size pattern(b.squares_x, b.squares_y);
        if (!cv::findChessboardCorners(grey, pattern, corners,
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
            return;
        cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
        auto pts = chessboard_points(b);
        // The corner order is ambiguous up to a half turn; the first square (up-left of corner 0,
        // beyond it from corner 1 and the next row) is black on the printed board.
        const cv::Point2f c0 = corners[0], dx = corners[1] - corners[0],
                          dy = corners[static_cast<size_t>(b.squares_x)] - corners[0];
        const cv::Point2f probe = c0 - 0.5f * dx - 0.5f * dy;
        const cv::Point2f far = corners.back() + 0.5f * dx + 0.5f * dy;
        const cv::Rect img_rect(0, 0, grey.cols, grey.rows);
        if (img_rect.contains(probe) && img_rect.contains(far) &&
            grey.at<uint8_t>(cv::Point(probe)) > grey.at<uint8_t>(cv::Point(far)))
            std::reverse(corners.begin(), corners.end());
        obj.insert(obj.end(), pts.begin(), pts.end());
        img.insert(img.end(), corners.begin(), corners.end());
        return;
    }
    auto board = make_charuco(b);
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    auto params = cv::aruco::DetectorParameters::create();
    params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    cv::aruco::detectMarkers(grey, board->dictionary, marker_corners, marker_ids, params);
    if (marker_ids.empty()) return;
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    cv::Mat kmat = kcv ? cv::Mat(*kcv) : cv::Mat(), dmat = kcv ? cv::Mat(dist, true) : cv::Mat();
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board, corners, ids, kmat, dmat);
    for (size_t i = 0; i < ids.size(); ++i) {
        obj.push_back(board->chessboardCorners[static_cast<size_t>(ids[i])]);
        img.push_back(corners[i]);
    }
}

}  // namespace

std::string BoardSpec::str() const {
    if (kind == Kind::kChessboard) return fmt::format("chessboard:{}x{}:{}", squares_x, squares_y, square_m);
    return fmt::format("charuco:{}x{}:{}:{}:{}", squares_x, squares_y, square_m, marker_m, dictionary);
}

Result<BoardSpec> parse_board(std::string_view spec) {
    auto bad = [&] {
        return make_error("board '{}': expected charuco:<X>x<Y>:<square_m>:<marker_m>:<DICT_...> or "
                          "chessboard:<X>x<Y>:<square_m> (inner corners)", spec);
    };
    std::vector<std::string> parts;
    size_t at = 0;
    while (at <= spec.size()) {
        size_t end = spec.find(':', at);
        if (end == std::string_view::npos) end = spec.size();
        parts.emplace_back(spec.substr(at, end - at));
        at = end + 1;
    }
    BoardSpec b;
    if (parts.size() < 3) return bad();
    if (parts[0] == "chessboard" && parts.size() == 3) b.kind = BoardSpec::Kind::kChessboard;
    else if (parts[0] == "charuco" && parts.size() == 5) b.kind = BoardSpec::Kind::kCharuco;
    else return bad();
    if (std::sscanf(parts[1].c_str(), "%dx%d", &b.squares_x, &b.squares_y) != 2 || b.squares_x < 2 ||
        b.squares_y < 2)
        return bad();
    try {
        b.square_m = std::stod(parts[2]);
        if (b.kind == BoardSpec::Kind::kCharuco) b.marker_m = std::stod(parts[3]);
    } catch (...) {
        return bad();
    }
    if (b.square_m <= 0 || (b.kind == BoardSpec::Kind::kCharuco && (b.marker_m <= 0 || b.marker_m >= b.square_m)))
        return make_error("board '{}': need 0 < marker_m < square_m", spec);
    if (b.kind == BoardSpec::Kind::kCharuco) {
        b.dictionary = parts[4];
        if (!dictionaries().count(b.dictionary)) {
            std::string allowed;
            for (const auto& [k, v] : dictionaries()) allowed += (allowed.empty() ? "" : ", ") + k;
            return make_error("board '{}': dictionary '{}' unknown; allowed: {}", spec, b.dictionary, allowed);
        }
    }
    return b;
}

Pose make_pose(const cv::Vec3d& t, const cv::Vec3d& rvec) {
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    Pose p = Pose::eye();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) p(i, j) = r(i, j);
        p(i, 3) = t[i];
    }
    return p;
}

Pose inverse(const Pose& p) {
    Pose q = Pose::eye();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) q(i, j) = p(j, i);
        q(i, 3) = -(p(0, i) * p(0, 3) + p(1, i) * p(1, 3) + p(2, i) * p(2, 3));
    }
    return q;
}

double rotation_error_deg(const Pose& a, const Pose& b) {
    const Pose d = inverse(a) * b;
    const double c = std::clamp((d(0, 0) + d(1, 1) + d(2, 2) - 1) / 2, -1.0, 1.0);
    return std::acos(c) * 180 / M_PI;
}

double translation_error_m(const Pose& a, const Pose& b) {
    return std::sqrt(std::pow(a(0, 3) - b(0, 3), 2) + std::pow(a(1, 3) - b(1, 3), 2) + std::pow(a(2, 3) - b(2, 3), 2));
}

cv::Matx33d Intrinsics::camera_matrix_opencv() const {
    return {fx, 0, cx - 0.5, 0, fy, cy - 0.5, 0, 0, 1};
}

Result<PoseEstimate> estimate_board_pose(const BoardSpec& board, const std::vector<cv::Mat>& views,
                                         const Intrinsics& k) {
    if (k.fx <= 0 || k.fy <= 0) return make_error("intrinsics fx = {}, fy = {} must be > 0", k.fx, k.fy);
    const cv::Matx33d kcv = k.camera_matrix_opencv();
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img;
    PoseEstimate e;
    for (const auto& v : views) {
        if (v.empty()) continue;
        const size_t before = obj.size();
        try {
            detect(board, v, &kcv, k.distortion, obj, img);
        } catch (const cv::Exception& ex) {
            return make_error("target detection failed on a {}x{} view: {}", v.cols, v.rows, ex.what());
        }
        e.views_used += obj.size() > before;
    }
    if (e.views_used == 0)
        return make_error("the target {} was not found in any of {} view(s)", board.str(), views.size());
    if (obj.size() < 6)
        return make_error("only {} target corners found; need at least 6 for a pose", obj.size());
    cv::Mat dist(k.distortion, true);
    cv::Vec3d rvec, tvec;
    try {
        if (!cv::solvePnP(obj, img, kcv, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
            return make_error("solvePnP did not converge on {} corners", obj.size());
    } catch (const cv::Exception& ex) {
        return make_error("solvePnP failed on {} corners: {}", obj.size(), ex.what());
    }
    std::vector<cv::Point2f> reproj;
    cv::projectPoints(obj, rvec, tvec, kcv, dist, reproj);
    double se = 0;
    for (size_t i = 0; i < img.size(); ++i) se += std::pow(cv::norm(reproj[i] - img[i]), 2);
    e.rms_px = std::sqrt(se / img.size());
    e.corners = static_cast<int>(obj.size());
    e.camera_from_board = make_pose(tvec, rvec);
    return e;
}

cv::Mat draw_board(const BoardSpec& b, int px, cv::Matx33d* board_from_image) {
    const int w = (b.squares_x + 2) * px, h = (b.squares_y + 2) * px;
    cv::Mat img(h, w, CV_8UC1, cv::Scalar(255));
    if (b.kind == BoardSpec::Kind::kCharuco) {
        cv::Mat inner;
        make_charuco(b)->draw(cv::Size(b.squares_x * px, b.squares_y * px), inner, 0, 1);
        inner.copyTo(img(cv::Rect(px, px, b.squares_x * px, b.squares_y * px)));
    } else {
        // squares_x by squares_y inner corners: one more square each way, first square black.
        for (int y = 0; y <= b.squares_y; ++y)
            for (int x = 0; x <= b.squares_x; ++x)
                if ((x + y) % 2 == 0) img(cv::Rect((x + 0) * px + px / 2, (y + 0) * px + px / 2, px, px)).setTo(0);
    }
    if (board_from_image) {
        const double s = b.square_m / px;
        if (b.kind == BoardSpec::Kind::kCharuco) {
            // The board's own corner coordinates decide the frame (OpenCV changed the ChArUco
            // origin between releases): fit the image-to-board homography to detected corners.
            std::vector<cv::Point3f> obj;
            std::vector<cv::Point2f> pix;
            detect(b, img, nullptr, {}, obj, pix);
            std::vector<cv::Point2f> plane;
            for (const auto& o : obj) plane.emplace_back(o.x, o.y);
            if (plane.size() >= 4) *board_from_image = cv::Matx33d(cv::findHomography(pix, plane, 0));
        } else {
            // Inner corner (i, j) at board ((i+1) s, (j+1) s) is drawn at pixel edge px/2 + (i+1) px,
            // i.e. OpenCV pixel coordinate px/2 + (i+1) px - 0.5.
            const double off = px / 2.0 - 0.5;
            *board_from_image = cv::Matx33d(s, 0, -off * s, 0, s, -off * s, 0, 0, 1);
        }
    }
    return img;
}

cv::Mat render_view(const BoardSpec& b, const Intrinsics& k, const Pose& cfb, cv::Size size, int px) {
    cv::Matx33d board_from_image;
    cv::Mat flat = draw_board(b, px, &board_from_image);
    const cv::Matx33d kcv = k.camera_matrix_opencv();
    // Plane z = 0 of the board to the image: K [r1 r2 t].
    cv::Matx33d rt(cfb(0, 0), cfb(0, 1), cfb(0, 3), cfb(1, 0), cfb(1, 1), cfb(1, 3), cfb(2, 0), cfb(2, 1), cfb(2, 3));
    cv::Matx33d h = kcv * rt * board_from_image;
    cv::Mat out(size, CV_8UC1, cv::Scalar(128));
    cv::warpPerspective(flat, out, cv::Mat(h), size, cv::INTER_AREA, cv::BORDER_TRANSPARENT);
    return out;
}

Pose world_from_camera(const Pose& world_from_board, const Pose& camera_from_board) {
    return world_from_board * inverse(camera_from_board);
}

Result<void> write_calibration(const std::string& path, const std::string& exhibit, const CameraCalibration& cam) {
    YAML::Node root;
    {
        std::ifstream in(path);
        if (in) {
            try {
                root = YAML::Load(in);
            } catch (const YAML::Exception& e) {
                return make_error("{}:{}: cannot parse existing calibration file: {}", path, e.mark.line + 1, e.msg);
            }
        }
    }
    if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
    root["exhibit"] = exhibit;
    YAML::Node c;
    YAML::Node m(YAML::NodeType::Sequence);
    m.SetStyle(YAML::EmitterStyle::Flow);
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) m.push_back(cam.world_from_camera(row, col));
    c["world_from_camera"] = m;
    c["rms_reprojection_px"] = cam.rms_px;
    c["corners"] = cam.corners;
    c["views"] = cam.views;
    c["board"] = cam.board;
    char stamp[32];
    std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    c["calibrated_at"] = std::string(stamp);
    root["cameras"][cam.camera_id] = c;
    YAML::Emitter out;
    out.SetDoublePrecision(9);
    out << YAML::Comment("Written by holo-calibrate. world_from_camera: 4x4, column-major, metres "
                         "(msgs::CameraInfo convention)")
        << YAML::Newline << root;
    // Atomically, so a node reading the file never sees half of it.
    return files::write_file_atomic(path, std::string(out.c_str()) + "\n");
}

Result<CameraCalibration> read_calibration(const std::string& path, const std::string& camera_id) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
        return make_error("{}: {}", path, e.msg);
    }
    YAML::Node c = root["cameras"][camera_id];
    if (!c) return make_error("{}: no entry cameras.{}", path, camera_id);
    YAML::Node m = c["world_from_camera"];
    if (!m || !m.IsSequence() || m.size() != 16)
        return make_error("{}:{}: cameras.{}.world_from_camera must be a list of 16 numbers", path,
                          c.Mark().line + 1, camera_id);
    CameraCalibration cam;
    cam.camera_id = camera_id;
    try {
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) cam.world_from_camera(row, col) = m[col * 4 + row].as<double>();
        cam.rms_px = c["rms_reprojection_px"].as<double>(0);
        cam.corners = c["corners"].as<int>(0);
        cam.views = c["views"].as<int>(0);
        cam.board = c["board"].as<std::string>("");
    } catch (const YAML::Exception& e) {
        return make_error("{}:{}: cameras.{}: {}", path, e.mark.line + 1, camera_id, e.msg);
    }
    const Pose& p = cam.world_from_camera;
    const cv::Matx33d r(p(0, 0), p(0, 1), p(0, 2), p(1, 0), p(1, 1), p(1, 2), p(2, 0), p(2, 1), p(2, 2));
    const double orth = cv::norm(r.t() * r - cv::Matx33d::eye(), cv::NORM_INF);
    const double last = std::abs(p(3, 0)) + std::abs(p(3, 1)) + std::abs(p(3, 2)) + std::abs(p(3, 3) - 1.0);
    if (!(orth < 1e-4) || !(last < 1e-9) || !(cv::determinant(r) > 0))
        return make_error("{}:{}: cameras.{}.world_from_camera is not a rigid transform (column-major 4x4: "
                          "orthonormal rotation, last row 0 0 0 1; found |R^T R - I| = {:.3g}, det R = {:.3g}, "
                          "last row {} {} {} {})",
                          path, m.Mark().line + 1, camera_id, orth, cv::determinant(r), p(3, 0), p(3, 1), p(3, 2),
                          p(3, 3));
    return cam;
}

Result<std::optional<CameraCalibration>> read_calibration_if_present(const std::string& path,
                                                                     const std::string& camera_id) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return std::optional<CameraCalibration>();
    try {
        const YAML::Node root = YAML::LoadFile(path);
        const YAML::Node cams = root.IsMap() ? root["cameras"] : YAML::Node();
        if (!cams || (cams.IsMap() && !cams[camera_id])) return std::optional<CameraCalibration>();
        if (!cams.IsMap()) return make_error("{}:{}: cameras: expected a map camN: {{...}}", path, cams.Mark().line + 1);
    } catch (const YAML::Exception& e) {
        return make_error("{}:{}: {}", path, e.mark.line + 1, e.msg);
    }
    auto c = read_calibration(path, camera_id);
    if (!c) return c.error();
    return std::optional<CameraCalibration>(std::move(c.value()));
}

}  // namespace holo::calib
