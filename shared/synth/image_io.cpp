#include "shared/synth/image_io.hpp"

#include <cmath>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/core/atomic_file.hpp"

namespace holo::synth {

namespace {

Result<void> write_exr_file(const std::filesystem::path& path, const cv::Mat& img) {
    try {
        Imf::Header header(img.cols, img.rows);
        header.compression() = Imf::ZIP_COMPRESSION;
        const int nc = img.channels();
        const char* names3[] = {"R", "G", "B"};
        const char* names1[] = {"Y"};
        const char** names = nc == 3 ? names3 : names1;
        for (int c = 0; c < nc; ++c) header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
        Imf::OutputFile file(path.string().c_str(), header);
        Imf::FrameBuffer fb;
        auto* base = reinterpret_cast<char*>(img.data);
        size_t xs = sizeof(float) * nc, ys = img.step[0];
        for (int c = 0; c < nc; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
        file.setFrameBuffer(fb);
        file.writePixels(img.rows);
    } catch (const std::exception& e) {
        return make_error("{}: cannot write EXR: {}", path.string(), e.what());
    }
    return ok();
}

}  // namespace

Result<void> write_exr(const std::filesystem::path& path, const cv::Mat& image) {
    if (image.empty() || (image.type() != CV_32FC3 && image.type() != CV_32FC1))
        return make_error("{}: write_exr needs a CV_32FC3 or CV_32FC1 image", path.string());
    cv::Mat img = image.isContinuous() ? image : image.clone();
    return files::write_atomic(path, [&](const std::filesystem::path& tmp) { return write_exr_file(tmp, img); });
}

Result<cv::Mat> read_exr(const std::filesystem::path& path) {
    try {
        Imf::InputFile file(path.string().c_str());
        Imath::Box2i dw = file.header().dataWindow();
        int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        bool rgb = file.header().channels().findChannel("R") != nullptr;
        int nc = rgb ? 3 : 1;
        cv::Mat img(h, w, nc == 3 ? CV_32FC3 : CV_32FC1);
        Imf::FrameBuffer fb;
        const char* names3[] = {"R", "G", "B"};
        const char* names1[] = {"Y"};
        const char** names = nc == 3 ? names3 : names1;
        size_t xs = sizeof(float) * nc, ys = img.step[0];
        char* base = reinterpret_cast<char*>(img.data) - dw.min.x * xs - dw.min.y * ys;
        for (int c = 0; c < nc; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return img;
    } catch (const std::exception& e) {
        return make_error("{}: cannot read EXR: {}", path.string(), e.what());
    }
}

Result<void> write_png(const std::filesystem::path& path, const cv::Mat& image) {
    if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1))
        return make_error("{}: write_png needs CV_8UC3 or CV_8UC1", path.string());
    cv::Mat out;
    if (image.channels() == 3)
        cv::cvtColor(image, out, cv::COLOR_RGB2BGR);
    else
        out = image;
    return files::write_atomic(path, [&](const std::filesystem::path& tmp) -> Result<void> {
        try {
            if (!cv::imwrite(tmp.string(), out)) return make_error("{}: cannot write PNG", path.string());
        } catch (const cv::Exception& e) {
            return make_error("{}: cannot write PNG: {}", path.string(), e.what());
        }
        return ok();
    });
}

Result<cv::Mat> read_png(const std::filesystem::path& path, bool grey) {
    cv::Mat img = cv::imread(path.string(), grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (img.empty()) return make_error("{}: cannot read image", path.string());
    if (!grey) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
    return img;
}

float linear_to_srgb(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

float srgb_to_linear(float s) {
    return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}

namespace {
// 4096-entry table: the transfer function is the hot spot of per-frame colour conversion.
struct SrgbTable {
    uint8_t lut[4097];
    SrgbTable() {
        for (int i = 0; i <= 4096; ++i) lut[i] = static_cast<uint8_t>(std::lround(255.0f * linear_to_srgb(i / 4096.0f)));
    }
};
const SrgbTable& table() {
    static const SrgbTable t;
    return t;
}
}  // namespace

cv::Mat to_srgb8(const cv::Mat& radiance, float exposure) {
    const SrgbTable& t = table();
    cv::Mat out(radiance.rows, radiance.cols, CV_8UC3);
    for (int v = 0; v < radiance.rows; ++v) {
        const float* in = radiance.ptr<float>(v);
        uint8_t* o = out.ptr<uint8_t>(v);
        for (int i = 0; i < radiance.cols * 3; ++i) {
            float x = std::clamp(in[i] * exposure, 0.0f, 1.0f);
            o[i] = t.lut[static_cast<int>(x * 4096.0f + 0.5f)];
        }
    }
    return out;
}

cv::Mat from_srgb8(const cv::Mat& srgb8) {
    float lut[256];
    for (int i = 0; i < 256; ++i) lut[i] = srgb_to_linear(i / 255.0f);
    cv::Mat out(srgb8.rows, srgb8.cols, CV_32FC3);
    for (int v = 0; v < srgb8.rows; ++v) {
        const uint8_t* in = srgb8.ptr<uint8_t>(v);
        float* o = out.ptr<float>(v);
        for (int i = 0; i < srgb8.cols * 3; ++i) o[i] = lut[in[i]];
    }
    return out;
}

cv::Mat tonemap_srgb8(const cv::Mat& radiance, float exposure) {
    cv::Mat mapped(radiance.size(), CV_32FC3);
    for (int v = 0; v < radiance.rows; ++v) {
        const float* in = radiance.ptr<float>(v);
        float* o = mapped.ptr<float>(v);
        for (int i = 0; i < radiance.cols * 3; ++i) {
            float x = std::max(in[i] * exposure, 0.0f);
            o[i] = x / (1.0f + x) * 1.6f;  // 1.6: mid-greys of about 0.5 stay near their sRGB value
        }
    }
    return to_srgb8(mapped);
}

}  // namespace holo::synth
