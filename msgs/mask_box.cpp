#include "msgs/mask_box.hpp"

#include <algorithm>
#include <cstring>

namespace holo::msgs {

PixelBox mask_box(const uint8_t* mask, size_t step, int width, int height) {
    PixelBox b{width, height, -1, -1};
    for (int y = 0; y < height; ++y) {
        const uint8_t* row = mask + size_t(y) * step;
        int first = 0;
        for (uint64_t word = 0; first + 8 <= width; first += 8) {
            std::memcpy(&word, row + first, sizeof word);
            if (word != 0) break;
        }
        while (first < width && row[first] == 0) ++first;
        if (first == width) continue;
        int last = width - 1;
        while (row[last] == 0) --last;
        b.x0 = std::min(b.x0, first);
        b.x1 = std::max(b.x1, last);
        if (b.y1 < 0) b.y0 = y;
        b.y1 = y;
    }
    return b.x1 < 0 ? PixelBox{} : b;
}

}  // namespace holo::msgs
