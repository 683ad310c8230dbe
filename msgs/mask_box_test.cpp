#include "msgs/mask_box.hpp"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

namespace holo::msgs {
namespace {

TEST(MaskBox, AnEmptyMaskHasAnEmptyBox) {
    std::vector<uint8_t> m(37 * 5, 0);
    EXPECT_TRUE(mask_box(m.data(), 37, 37, 5).empty());
    EXPECT_TRUE(mask_box(nullptr, 0, 0, 0).empty());
}

TEST(MaskBox, HoldsEverySetByteOnRowsWithAPaddedStride) {
    const int w = 37, h = 9;
    const size_t step = 48;  // padding beyond the width is never read as mask
    std::vector<uint8_t> m(step * h, 0);
    for (size_t y = 0; y < size_t(h); ++y) std::fill(m.begin() + y * step + w, m.begin() + (y + 1) * step, 255);
    m[2 * step + 30] = 255;
    m[5 * step + 9] = 1;
    m[6 * step + 36] = 255;  // the last column: past the last whole eight-byte word
    const PixelBox b = mask_box(m.data(), step, w, h);
    EXPECT_EQ(b.x0, 9);
    EXPECT_EQ(b.x1, 36);
    EXPECT_EQ(b.y0, 2);
    EXPECT_EQ(b.y1, 6);
    EXPECT_EQ(b.width(), 28);
    EXPECT_EQ(b.height(), 5);
}

TEST(MaskBox, OnePixel) {
    std::vector<uint8_t> m(16 * 16, 0);
    m[7 * 16 + 0] = 255;
    const PixelBox b = mask_box(m.data(), 16, 16, 16);
    EXPECT_EQ(b.x0, 0);
    EXPECT_EQ(b.x1, 0);
    EXPECT_EQ(b.y0, 7);
    EXPECT_EQ(b.y1, 7);
}

}  // namespace
}  // namespace holo::msgs
