#include "shared/eval/io.hpp"

#include <cmath>
#include <fstream>
#include <system_error>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/core/atomic_file.hpp"
#include "shared/core/check.hpp"

namespace holo::eval {
namespace fs = std::filesystem;
namespace {

Result<void> make_parent(const fs::path& path) {
    std::error_code ec;
    if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
    if (ec) return make_error("{}: cannot create directory {}: {}", path.string(),
                              path.parent_path().string(), ec.message());
    return ok();
}

// Reads the named channels as float planes of one interleaved CV_32FC(n) matrix.
Result<cv::Mat> read_channels(const fs::path& path, const std::vector<std::string>& names) {
    try {
        Imf::InputFile file(path.c_str());
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1;
        const int h = dw.max.y - dw.min.y + 1;
        std::string have;
        for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
        {
            if (!have.empty()) have += ", ";
            have += it.name();
        }
        for (const auto& n : names)
            if (!file.header().channels().findChannel(n))
                return make_error("{}: no channel '{}' (has: {})", path.string(), n, have);
        const int nc = int(names.size());
        cv::Mat out(h, w, CV_32FC(nc));
        const size_t xs = sizeof(float) * nc, ys = xs * size_t(w);
        // OpenEXR addresses pixel (x, y) of the data window at base + x * xs + y * ys.
        char* origin = reinterpret_cast<char*>(out.data) - ptrdiff_t(dw.min.x) * ptrdiff_t(xs) -
                       ptrdiff_t(dw.min.y) * ptrdiff_t(ys);
        Imf::FrameBuffer fb;
        for (int c = 0; c < nc; ++c)
            fb.insert(names[size_t(c)], Imf::Slice(Imf::FLOAT, origin + c * sizeof(float), xs, ys,
                                                   1, 1, 0.0));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return out;
    } catch (const std::exception& e) {
        return make_error("{}: cannot read OpenEXR: {}", path.string(), e.what());
    }
}

Result<void> write_channels(const fs::path& path, const cv::Mat& m,
                            const std::vector<std::string>& names) {
    HOLO_CHECK(m.depth() == CV_32F && m.channels() == int(names.size()),
               "write_exr: expected %zu float channels, got type %d", names.size(), m.type());
    if (auto r = make_parent(path); !r) return r;
    cv::Mat c = m.isContinuous() ? m : m.clone();
    try {
        Imf::Header header(c.cols, c.rows);
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const auto& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
        const size_t nc = names.size();
        const size_t xs = sizeof(float) * nc, ys = xs * size_t(c.cols);
        Imf::FrameBuffer fb;
        for (size_t k = 0; k < nc; ++k)
            fb.insert(names[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(c.data) + k * sizeof(float), xs, ys));
        return files::write_atomic(path, [&](const fs::path& tmp) -> Result<void> {
            Imf::OutputFile file(tmp.c_str(), header);
            file.setFrameBuffer(fb);
            file.writePixels(c.rows);
            return ok();
        });
    } catch (const std::exception& e) {
        return make_error("{}: cannot write OpenEXR: {}", path.string(), e.what());
    }
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) {
        if (ch == '"') q += '"';
        q += ch;
    }
    return q + "\"";
}

}  // namespace

Result<cv::Mat> read_exr_rgb(const fs::path& path) { return read_channels(path, {"R", "G", "B"}); }

Result<cv::Mat> read_exr_channel(const fs::path& path, const std::string& channel) {
    return read_channels(path, {channel});
}

Result<void> write_exr_rgb(const fs::path& path, const cv::Mat& rgb) {
    return write_channels(path, rgb, {"R", "G", "B"});
}

Result<void> write_exr_channel(const fs::path& path, const cv::Mat& mono, const std::string& channel) {
    return write_channels(path, mono, {channel});
}

Result<void> write_png(const fs::path& path, const cv::Mat& image) {
    HOLO_CHECK(image.type() == CV_8UC3 || image.type() == CV_8UC1,
               "write_png: expected CV_8UC3 or CV_8UC1, got %d", image.type());
    if (auto r = make_parent(path); !r) return r;
    cv::Mat bgr = image;
    if (image.channels() == 3) cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
    return files::write_atomic(path, [&](const fs::path& tmp) -> Result<void> {
        try {
            if (!cv::imwrite(tmp.string(), bgr)) return make_error("{}: cannot write PNG", path.string());
        } catch (const cv::Exception& e) {
            return make_error("{}: cannot write PNG: {}", path.string(), e.what());
        }
        return ok();
    });
}

Result<void> write_text_file(const fs::path& path, std::string_view text) {
    if (auto r = make_parent(path); !r) return r;
    return files::write_file_atomic(path, text);
}

CsvTable::CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}

void CsvTable::add_row(std::vector<std::string> row) {
    HOLO_CHECK(row.size() == header_.size(), "CsvTable: row has %zu fields, header %zu", row.size(),
               header_.size());
    rows_.push_back(std::move(row));
}

std::string CsvTable::str() const {
    std::string out;
    auto line = [&](const std::vector<std::string>& r) {
        for (size_t i = 0; i < r.size(); ++i) {
            if (i) out += ',';
            out += csv_field(r[i]);
        }
        out += '\n';
    };
    line(header_);
    for (const auto& r : rows_) line(r);
    return out;
}

std::string num(double x, int digits) {
    if (!std::isfinite(x)) return "n/a";
    return fmt::format("{:.{}g}", x, digits);
}

std::string markdown_table(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows) {
    auto cell = [](const std::string& s) {
        std::string o;
        for (char ch : s) {
            if (ch == '|') o += '\\';
            o += ch == '\n' ? ' ' : ch;
        }
        return o;
    };
    std::string out = "|";
    for (const auto& h : header) {
        out += ' ';
        out += cell(h);
        out += " |";
    }
    out += "\n|";
    for (size_t i = 0; i < header.size(); ++i) out += i == 0 ? " --- |" : " ---: |";
    out += "\n";
    for (const auto& r : rows) {
        out += "|";
        for (size_t i = 0; i < header.size(); ++i) {
            out += ' ';
            if (i < r.size()) out += cell(r[i]);
            out += " |";
        }
        out += "\n";
    }
    return out;
}

}  // namespace holo::eval
