#pragma once
// Raw playback copies of frame-cache entries. A cache frame is a PNG (colour) and a ZIP-compressed
// float EXR (depth): compact and viewable, but decoding both costs a synthetic camera driver about
// 12 ms of CPU per 640x360 frame, its whole budget (docs/perf/graph.md). The raw copy
// beside them, dir/cam<k>/rgbd_<index>.raw, holds the same pixels uncompressed (a header, then the
// RGB8 rows, then the float depth rows), so playing it is two reads from the page cache. Both
// formats are lossless, so a raw copy holds exactly the bytes the PNG and EXR decode to.
//
// A raw copy records the size and modification time of the PNG and the EXR it was made from; when
// either differs (the cache was re-rendered), the copy is stale and is made again.
// Thread-safety: every function is reentrant. A copy is written to a temporary name and renamed,
// so processes playing the same cache never read a torn one.

#include <cstdint>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"

namespace holo::synth {

/// dir/cam<k>/rgbd_<index:05>.raw ("background" for kBackgroundIndex).
std::filesystem::path cache_raw_path(const std::filesystem::path& dir, int camera, int64_t index);

/// Writes the raw copy of cache entry (camera, index) from rgb8 (CV_8UC3, RGB) and depth
/// (CV_32FC1), which must be what its PNG and EXR hold; they must exist (their stat is recorded).
Result<void> write_raw_frame(const std::filesystem::path& dir, int camera, int64_t index, const cv::Mat& rgb8,
                             const cv::Mat& depth);

/// Reads the raw copy into rgb8 / depth (reallocated only when the size changes). False when there
/// is none or it is stale (the PNG or EXR changed since, or a source is missing); an error when it
/// exists, is current and cannot be read (truncated, bad header).
Result<bool> read_raw_frame(const std::filesystem::path& dir, int camera, int64_t index, cv::Mat& rgb8,
                            cv::Mat& depth);

/// What play_cached_frame did, summed over calls.
struct CachePlayStats {
    uint64_t raw_reads = 0;      ///< frames read from a current raw copy
    uint64_t decodes = 0;        ///< frames decoded from PNG + EXR (no current raw copy)
    uint64_t raw_failures = 0;   ///< raw copies that could not be written or read (then decoded)
    std::string last_failure;    ///< the message of the last of those
};

/// One cache frame for playback: the raw copy when it is current, else the PNG and EXR decoded
/// (read_cached_frame) and a raw copy written for the next time. A raw copy that cannot be written
/// (disk full, read-only cache) or read is counted in `stats` and the frame decoded; the result is
/// an error only when the PNG / EXR cannot be read either.
Result<void> play_cached_frame(const std::filesystem::path& dir, int camera, int64_t index, cv::Mat& rgb8,
                               cv::Mat& depth, CachePlayStats& stats);

}  // namespace holo::synth
