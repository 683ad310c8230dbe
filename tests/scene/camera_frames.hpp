#pragma once
// One synthetic camera frame of an exhibit, for the tests of time-dependent exhibit keys
// (sensor.exposure_steps, lighting_steps).

#include <cstdint>

#include <gtest/gtest.h>

#include "shared/synth/synthetic_camera.hpp"

namespace holo::synth::testing {

/// Frame k of camera c (k < 0: its gamma_s background frame), rendered on 2 threads.
inline CameraFrame render_frame(const scene::Exhibit& ex, int c, int k) {
    CameraFrame f;
    auto cam = SyntheticCamera::create(ex, c, 2);
    if (!cam.ok()) {
        ADD_FAILURE() << "camera " << c << ": " << cam.error().message;
        return f;
    }
    if (k < 0)
        (*cam)->render_background(f);
    else
        (*cam)->render(static_cast<uint64_t>(k), f);
    return f;
}

}  // namespace holo::synth::testing
