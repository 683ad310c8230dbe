#pragma once
// File helpers of the evaluation: OpenEXR for HDR colour and depth (ground-truth caches, the
// tracer's output views), OpenCV for PNG, and the CSV / Markdown writers behind docs/results/.
// Colour matrices here are CV_32FC3 in R, G, B channel order (not OpenCV's BGR); write_png
// swaps to BGR itself.
//
// Thread-safety: every function is reentrant (no shared state).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"

namespace holo::eval {

/// Reads channels R, G, B of an OpenEXR file (half or float) into CV_32FC3 (RGB order).
/// A missing channel is an error naming the file and the channels it has.
Result<cv::Mat> read_exr_rgb(const std::filesystem::path& path);
/// Reads one channel (e.g. "Z" or "Y") into CV_32FC1.
Result<cv::Mat> read_exr_channel(const std::filesystem::path& path, const std::string& channel);
/// Writes CV_32FC3 (RGB order) as float R, G, B, ZIP-compressed; creates parent directories.
Result<void> write_exr_rgb(const std::filesystem::path& path, const cv::Mat& rgb);
/// Writes CV_32FC1 as a single float channel named `channel`.
Result<void> write_exr_channel(const std::filesystem::path& path, const cv::Mat& mono,
                               const std::string& channel);
/// Writes CV_8UC3 (RGB order) or CV_8UC1 as PNG; creates parent directories.
Result<void> write_png(const std::filesystem::path& path, const cv::Mat& image);

/// Writes `text` to `path` atomically (temporary file + rename), creating parent directories.
Result<void> write_text_file(const std::filesystem::path& path, std::string_view text);

/// A CSV table built in memory: a header, then rows of the same width. Fields holding a comma,
/// quote or newline are quoted (RFC 4180).
class CsvTable {
public:
    explicit CsvTable(std::vector<std::string> header);
    /// Appends a row; HOLO_CHECKs the width.
    void add_row(std::vector<std::string> row);
    std::string str() const;
    size_t rows() const { return rows_.size(); }
    const std::vector<std::string>& header() const { return header_; }
    const std::vector<std::vector<std::string>>& data() const { return rows_; }

private:
    std::vector<std::string> header_;
    std::vector<std::vector<std::string>> rows_;
};

/// Formats a number for tables: NaN as "n/a", otherwise fmt's %.{digits}g.
std::string num(double x, int digits = 4);
/// A GitHub-flavoured Markdown table (pipes in cells escaped).
std::string markdown_table(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows);

}  // namespace holo::eval
