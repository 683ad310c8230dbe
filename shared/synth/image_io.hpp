#pragma once
// Image files of the synthetic pipeline: OpenEXR (linear float, lossless ZIP) through the OpenEXR 3
// library, 8-bit PNG through libpng, and the sRGB transfer function. Images are cv::Mat in RGB channel
// order (not OpenCV's BGR): CV_32FC3 radiance, CV_32FC1 depth, CV_8UC3 sRGB colour.
// Thread-safety: every function is reentrant.

#include <filesystem>

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"

namespace holo::synth {

/// Writes a CV_32FC3 (channels R, G, B) or CV_32FC1 (channel Y) image as float OpenEXR.
Result<void> write_exr(const std::filesystem::path& path, const cv::Mat& image);
/// Reads an OpenEXR written by write_exr (or any RGB / Y float or half EXR) into CV_32FC3 / CV_32FC1.
Result<cv::Mat> read_exr(const std::filesystem::path& path);
/// Writes an RGB-ordered CV_8UC3 or CV_8UC1 image as PNG.
Result<void> write_png(const std::filesystem::path& path, const cv::Mat& image);
/// Reads a PNG into RGB order (CV_8UC3) or grey (CV_8UC1).
Result<cv::Mat> read_png(const std::filesystem::path& path, bool grey = false);

float linear_to_srgb(float linear);
float srgb_to_linear(float srgb);
/// Linear radiance (CV_32FC3) -> sRGB8, clamped: 1.0 maps to 255. `exposure` multiplies first.
cv::Mat to_srgb8(const cv::Mat& radiance, float exposure = 1.0f);
/// sRGB8 -> linear CV_32FC3.
cv::Mat from_srgb8(const cv::Mat& srgb8);
/// Tone map for docs: Reinhard x / (1 + x) after exposure, then sRGB8.
cv::Mat tonemap_srgb8(const cv::Mat& radiance, float exposure = 1.0f);

}  // namespace holo::synth
