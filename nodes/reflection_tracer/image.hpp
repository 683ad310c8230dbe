#pragma once
// The tracer's image types and the Kawase pyramids live in shared/image (holo::image, target
// holo::image), which the point-cloud merger uses too; the tracer's kernels name them as rt::.

#include "shared/image/image.hpp"
#include "shared/image/kawase.hpp"

namespace holo::rt {
using namespace holo::image;  // NOLINT(google-build-using-namespace): one vocabulary for both
}  // namespace holo::rt
