#include "shared/zed2/stereo_eval.hpp"

#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <limits>

#include <opencv2/imgcodecs.hpp>

namespace holo::zed2 {

DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& gt, int border) {
    CV_Assert(disparity.type() == CV_32F && gt.type() == CV_32F && disparity.size() == gt.size());
    DisparityScore s;
    long n = 0, b1 = 0, b2 = 0, b4 = 0, valid = 0;
    double abs_sum = 0;
    for (int v = 0; v < gt.rows; ++v) {
        const float* g = gt.ptr<float>(v);
        const float* d = disparity.ptr<float>(v);
        for (int u = border; u < gt.cols; ++u) {
            if (!(std::isfinite(g[u]) && g[u] > 0)) continue;
            ++n;
            if (!(d[u] > 0)) {
                ++b1, ++b2, ++b4;
                continue;
            }
            ++valid;
            const double e = std::abs(static_cast<double>(d[u]) - g[u]);
            abs_sum += e;
            b1 += e > 1.0;
            b2 += e > 2.0;
            b4 += e > 4.0;
        }
    }
    if (n == 0) return s;
    s.evaluated = static_cast<int>(n);
    s.bad1 = static_cast<double>(b1) / n;
    s.bad2 = static_cast<double>(b2) / n;
    s.bad4 = static_cast<double>(b4) / n;
    s.density = static_cast<double>(valid) / n;
    s.mean_abs = valid ? abs_sum / valid : 0;
    return s;
}

namespace {

Result<cv::Mat> load_npy(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return make_error("cannot read {}", path);
    char magic[8];
    in.read(magic, 8);
    if (!in || std::memcmp(magic, "\x93NUMPY", 6) != 0) return make_error("{}: not a .npy file", path);
    uint32_t header_len = 0;
    if (magic[6] == 1) {
        uint16_t l = 0;
        in.read(reinterpret_cast<char*>(&l), 2);
        header_len = l;
    } else {
        in.read(reinterpret_cast<char*>(&header_len), 4);
    }
    std::string header(header_len, '\0');
    in.read(header.data(), header_len);
    if (header.find("'descr': '<f4'") == std::string::npos)
        return make_error("{}: only little-endian float32 arrays are supported, header {}", path, header);
    if (header.find("'fortran_order': False") == std::string::npos)
        return make_error("{}: Fortran-order arrays are not supported", path);
    size_t sp = header.find("'shape': (");
    if (sp == std::string::npos) return make_error("{}: no shape in header", path);
    int rows = 0, cols = 0;
    if (std::sscanf(header.c_str() + sp + 10, "%d, %d", &rows, &cols) != 2 || rows <= 0 || cols <= 0)
        return make_error("{}: expected a 2-D shape, header {}", path, header);
    cv::Mat m(rows, cols, CV_32F);
    in.read(reinterpret_cast<char*>(m.data), static_cast<std::streamsize>(m.total() * sizeof(float)));
    if (!in) return make_error("{}: truncated data", path);
    cv::Mat bad = (m != m) | (m == std::numeric_limits<float>::infinity());  // NaN, inf -> unknown
    m.setTo(0, bad);
    return m;
}

}  // namespace

Result<cv::Mat> load_ground_truth(const std::string& path, double png_scale) {
    if (path.size() > 4 && path.substr(path.size() - 4) == ".npy") return load_npy(path);
    cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (raw.empty()) return make_error("cannot read ground truth image {}", path);
    if (raw.channels() != 1) return make_error("{}: expected a one-channel disparity image", path);
    cv::Mat out;
    raw.convertTo(out, CV_32F, 1.0 / png_scale);
    return out;
}

}  // namespace holo::zed2
