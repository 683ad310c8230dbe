#pragma once
// The compositor's kernels: tone mapping of the HDR views and their layout on the display(s) of a
// holographic pyramid. Pure functions over plain buffers (no windows, no rings).
//
// Layout geometry. Seen from above, the display's canvas has world +x to the right and world +y
// up (rows run towards -y). The inverted glass pyramid (apex down on the display centre) has one
// 45-degree face per side k, whose outward direction is s_k = (cos k*90deg, sin k*90deg). A
// visitor at side k looks horizontally at face k; a ray from the eye that meets the face is
// reflected straight down onto the display. Following such rays gives the mapping each view needs:
//   - up in the view    -> s_k (away from the centre: higher on the face is further out),
//   - right in the view -> r_k = (-s_k) x z (the visitor's right).
// (r_k, s_k) is a left-handed pair, so every view is mirrored as well as rotated: the glass is a
// mirror. The four-monitor layout puts view k on monitor k; how a monitor lies under its face is a
// property of the exhibit, so each monitor's rotation and mirror are parameters.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace holo::compositor {

using IMat2 = glm::mat<2, 2, int, glm::defaultp>;

enum class ToneOperator { kAces, kReinhard, kClamp };

/// Linear HDR -> display-referred [0, 1] (before the sRGB curve).
glm::vec3 tone_map(const glm::vec3& hdr, float exposure, ToneOperator op);
/// The sRGB transfer curve, [0, 1] -> 8 bits (rounded).
uint8_t encode_srgb8(float linear01);

/// How one view lands on the canvas: canvas offset = m * view offset, offsets from the centres of
/// the view and of its region (x right, y down in both). m is a signed permutation matrix.
struct Placement {
    glm::ivec2 centre_px{0};   ///< canvas position of the view's centre (between pixels when even)
    IMat2 m{1};
};

/// A rotation (multiples of 90 degrees, counter-clockwise as seen on the canvas) after an optional
/// mirror of the view's x axis.
IMat2 view_transform(int rotation_deg, bool mirror_x);

/// The transform the glass requires for the view of side k (see the file comment).
IMat2 glass_transform(int side);

struct Layout {
    int width = 0, height = 0;                ///< canvas pixels
    int view_width = 0, view_height = 0;
    std::array<Placement, 4> views;
};

/// One screen under the pyramid: the views in a cross around the centre, view k towards side k,
/// each `distance_px` from the canvas centre (its centre), transformed by glass_transform(k).
/// Canvas of canvas_px x canvas_px (0 = 3 x view size, with distance = view size).
Layout cross_layout(int view_w, int view_h, int canvas_px = 0, int distance_px = 0);

/// Four monitors side by side in one strip (monitor k at x = k * view_w), each view transformed by
/// its own rotation and mirror.
Layout four_monitor_layout(int view_w, int view_h, const std::array<IMat2, 4>& transforms);

/// Tone-maps and places the views into an RGBA8 canvas (row-major, 4 bytes a pixel, `stride`
/// bytes a row). views[k] is w*h linear RGB (nullptr = leave that region black).
/// `clear_background` false writes only the views' pixels and leaves the rest of the canvas as it
/// is: the background between the views never changes, so a caller that cleared it once (and
/// drew nothing else there since) skips rewriting most of a cross canvas (5/9 of it) per frame.
/// Only the span of each view row between its first and last pixel of non-zero bytes is
/// tone-mapped; the pixels outside it get the value of a zero radiance, computed once.
/// The rows are tone-mapped eight floats at a time where the CPU has AVX2 (the same bytes);
/// allow_avx2 false keeps them on SSE2 (bench_compositor's baseline, the tests' second path).
void compose(const Layout& layout, std::span<const glm::vec3* const> views, float exposure,
             ToneOperator op, uint8_t* canvas, size_t stride, bool clear_background = true,
             bool allow_avx2 = true);
/// The same with view rows `view_stride` bytes apart (0 = w * 12, packed), so the views can be
/// read where they lie, e.g. in a ring slot.
void compose(const Layout& layout, std::span<const glm::vec3* const> views, size_t view_stride, float exposure,
             ToneOperator op, uint8_t* canvas, size_t stride, bool clear_background = true,
             bool allow_avx2 = true);

/// What compose() last wrote into one canvas, so that the next compose() into the same canvas
/// writes only what changes: per view row (4 x view height, view k's rows first), the span of
/// pixels that compose() tone-mapped (the row's first to last pixel of non-zero bytes; lo > hi:
/// none); every other pixel of the view's region then holds the value of a zero radiance. The
/// next compose() tone-maps its own spans and writes the union of both spans per row, plus
/// nothing else. Used only for the same view size, exposure and operator and without
/// clear_background; call invalidate() when anything else writes into the views' regions (a red
/// stale frame, a copy of another canvas). The tracer leaves every pixel the object does not
/// cover at 0, about 80 % of a view, and the same pixels from frame to frame.
struct CanvasSpans {
    std::vector<int32_t> lo, hi;
    int view_width = 0, view_height = 0;
    float exposure = 0.0f;
    ToneOperator op = ToneOperator::kAces;
    bool valid = false;
    void invalidate() { valid = false; }
};

/// compose() with view rows `view_stride` bytes apart that skips, with `spans`, the pixels of
/// the canvas that keep their value (see CanvasSpans; nullptr: every view pixel is written). The
/// canvas is the same, byte for byte, as compose() without spans would leave it.
void compose(const Layout& layout, std::span<const glm::vec3* const> views, size_t view_stride, float exposure,
             ToneOperator op, uint8_t* canvas, size_t stride, bool clear_background, CanvasSpans* spans,
             bool allow_avx2 = true);

/// Where view pixel centre (x, y) lands on the canvas (pixel indices).
glm::ivec2 canvas_pixel(const Layout& layout, int view, int x, int y);

}  // namespace holo::compositor
