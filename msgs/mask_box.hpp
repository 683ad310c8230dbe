#pragma once
// The box around a mask's foreground: the pixels of a MaskFrame's or ForegroundFrame's `mask`
// plane (kMono8, non-zero = foreground) that the nodes after the subtractor restrict their
// per-pixel work to, since everything outside it is background.

#include <cstddef>
#include <cstdint>

namespace holo::msgs {

/// Columns x0..x1 and rows y0..y1 of an image, bounds inclusive; empty when x1 < x0 or y1 < y0.
struct PixelBox {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
    int width() const { return empty() ? 0 : x1 - x0 + 1; }
    int height() const { return empty() ? 0 : y1 - y0 + 1; }
};

/// The smallest box holding every non-zero byte of a `width` x `height` mask whose rows start
/// `step` bytes apart; empty when no byte is set. A row without a set byte is read eight bytes at
/// a time, and a row's scan stops at its first and last set byte.
PixelBox mask_box(const uint8_t* mask, size_t step, int width, int height);

}  // namespace holo::msgs
