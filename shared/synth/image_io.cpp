#include "shared/synth/image_io.hpp"

#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <opencv2/imgproc.hpp>
#include <png.h>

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

namespace {

// libpng directly rather than OpenCV's imgcodecs: that library loads about 140 shared libraries
// (GDAL, GDCM, HEIF, ...), and relocating them cost every node that writes or plays a PNG (the
// camera drivers, the tracer, the compositor) about 80 ms of CPU per start, most of its start-up
// (docs/reliability.md, "Start-up").
struct PngWriteError {
    std::jmp_buf jump;
    char message[200] = "";
};

void on_png_error(png_structp png, png_const_charp msg) {
    auto* e = static_cast<PngWriteError*>(png_get_error_ptr(png));
    std::snprintf(e->message, sizeof(e->message), "%s", msg);
    std::longjmp(e->jump, 1);
}

void on_png_warning(png_structp, png_const_charp) {}

// Writes `rows` (8-bit RGB or grey) to `f`. Only plain data lives across setjmp: a longjmp
// skips no destructor.
bool write_png_rows(std::FILE* f, int width, int height, bool rgb, png_bytep* rows, PngWriteError& err) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, on_png_error, on_png_warning);
    if (!png) {
        std::snprintf(err.message, sizeof(err.message), "out of memory");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(err.jump)) {
        png_destroy_write_struct(&png, info ? &info : nullptr);
        if (!err.message[0]) std::snprintf(err.message, sizeof(err.message), "out of memory");
        return false;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, rgb ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    // OpenCV's defaults (its imwrite wrote these files): the sub filter, zlib's fastest level and
    // run-length matching: a 1536x1536 canvas encodes in a few tens of milliseconds.
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, 3 /* Z_RLE */);
    png_write_info(png, info);
    png_write_image(png, rows);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return true;
}

}  // namespace

Result<void> write_png(const std::filesystem::path& path, const cv::Mat& image) {
    if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1))
        return make_error("{}: write_png needs CV_8UC3 or CV_8UC1", path.string());
    std::vector<png_bytep> rows(size_t(image.rows));
    for (int y = 0; y < image.rows; ++y) rows[size_t(y)] = const_cast<png_bytep>(image.ptr<uint8_t>(y));
    return files::write_atomic(path, [&](const std::filesystem::path& tmp) -> Result<void> {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) return make_error("{}: cannot write PNG: {}", path.string(), std::strerror(errno));
        PngWriteError err;
        const bool wrote = write_png_rows(f, image.cols, image.rows, image.channels() == 3, rows.data(), err);
        const bool closed = std::fclose(f) == 0;
        if (!wrote) return make_error("{}: cannot write PNG: {}", path.string(), err.message);
        if (!closed) return make_error("{}: cannot write PNG: short write", path.string());
        return ok();
    });
}

Result<cv::Mat> read_png(const std::filesystem::path& path, bool grey) {
    png_image im{};
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path.c_str()))
        return make_error("{}: cannot read image: {}", path.string(), im.message);
    im.format = grey ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
    // The header's size, before anything is allocated from it: libpng allows 2^31 - 1 per side.
    constexpr png_uint_32 kMaxSide = 1u << 15;
    if (im.width == 0 || im.height == 0 || im.width > kMaxSide || im.height > kMaxSide) {
        const png_uint_32 w = im.width, h = im.height;
        png_image_free(&im);
        return make_error("{}: cannot read image: {}x{} pixels (at most {} per side)", path.string(), w, h,
                          kMaxSide);
    }
    cv::Mat img(int(im.height), int(im.width), grey ? CV_8UC1 : CV_8UC3);
    // A background for images with alpha (composited onto black, as a plain RGB read would show them).
    const png_color black{0, 0, 0};
    if (!png_image_finish_read(&im, &black, img.data, png_int_32(img.step[0]), nullptr)) {
        const std::string why = im.message;
        png_image_free(&im);
        return make_error("{}: cannot read image: {}", path.string(), why);
    }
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
