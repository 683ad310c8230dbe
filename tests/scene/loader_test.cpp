// Exhibit files: the shipped exhibits load, and bad files fail with file:line:col and the key.

#include <gtest/gtest.h>

#include "shared/scene/scene.hpp"
#include "shared/testing/expect_has.hpp"

namespace holo::scene {
namespace {

using holo::testing::expect_has;

const std::filesystem::path kExhibits = std::filesystem::path(HOLO_SOURCE_DIR) / "configs/exhibits";

TEST(ExhibitLoader, ShippedExhibitsLoad) {
    for (const char* name : {"living_room", "kitchen", "gallery"}) {
        auto path = kExhibits / (std::string(name) + ".yaml");
        if (!std::filesystem::exists(path)) continue;
        auto ex = load_exhibit(path);
        ASSERT_TRUE(ex.ok()) << ex.error().message;
        EXPECT_EQ(ex->name, name);
        EXPECT_FALSE(ex->object.parts.empty());
        EXPECT_GE(ex->actors.size(), 2u) << "a visitor and a coloured object";
        EXPECT_EQ(ex->background.front().name, "pyramid_base");
        EXPECT_EQ(ex->content_hash.size(), 16u);
        // The object stands on the base's top plane and fits inside the pyramid.
        EXPECT_NEAR(ex->object.bounds_min.z, 0.0f, 0.02f);
        EXPECT_LT(glm::length(glm::vec2(ex->object.bounds_max)), ex->pyramid.base_size_m);
    }
}

TEST(ExhibitLoader, CamerasLookOutwardsFromTheirSide) {
    auto ex = load_exhibit(kExhibits / "living_room.yaml");
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    for (int k = 0; k < kSideCount; ++k) {
        msgs::CameraInfo c = ex->camera_info(k);
        glm::mat4 m = world_from_camera(c);
        glm::vec3 z(m[2]), pos(m[3]);
        float a = k * 3.14159265f / 2;
        glm::vec3 side(std::cos(a), std::sin(a), 0);
        EXPECT_GT(glm::dot(z, side), 0.9f) << "camera " << k << " looks outwards";
        EXPECT_GT(glm::dot(glm::vec3(pos), side), 0.2f) << "camera " << k << " sits on side " << k;
        EXPECT_LT(glm::vec3(m[1]).z, 0.0f) << "image y points down";
        EXPECT_EQ(std::string(c.camera_id), "cam" + std::to_string(k));
        // 110 x 70 degrees at 640 x 360.
        EXPECT_NEAR(2 * std::atan(0.5 * c.width / c.fx) * 180 / 3.14159265, 110.0, 1e-3);
        EXPECT_NEAR(2 * std::atan(0.5 * c.height / c.fy) * 180 / 3.14159265, 70.0, 1e-3);
        // View k's eye is on side k and the view looks back at the object.
        msgs::CameraInfo v = ex->view_info(k);
        glm::mat4 vm = world_from_camera(v);
        EXPECT_GT(glm::dot(glm::vec3(vm[3]), side), 0.3f);
        EXPECT_LT(glm::dot(glm::vec3(vm[2]), side), -0.5f);
    }
}

TEST(ExhibitLoader, ActorsFollowKeyframes) {
    auto ex = load_exhibit(kExhibits / "living_room.yaml");
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    const Actor& a = ex->actors.front();
    for (size_t i = 0; i + (a.loop ? 1 : 0) < a.path.size(); ++i) {  // a loop wraps its last key to the first
        const Keyframe& k = a.path[i];
        glm::vec3 p(a.world_from_actor(k.t_s)[3]);
        EXPECT_NEAR(glm::length(p - k.position), 0.0f, 1e-4f);
    }
}

std::string error_of(const std::string& yaml) {
    auto ex = parse_exhibit(yaml, "bad.yaml", kExhibits);
    return ex.ok() ? std::string("<loaded>") : ex.error().message;
}

const char* kMinimal = R"(name: tiny
virtual_object:
  name: ball
  parts:
    - mesh: {type: sphere, radius: 0.1}
      material: {f0: [1, 1, 1], roughness: 0.1}
background:
  - name: room
    mesh: {type: box, size: [4, 4, 3], inward: true}
    texture: {type: constant, color_a: [0.5, 0.5, 0.5]}
)";

TEST(ExhibitLoader, MinimalLoads) { EXPECT_EQ(error_of(kMinimal), "<loaded>"); }

TEST(ExhibitLoader, UnknownKeyIsLocated) {
    std::string y = kMinimal;
    y.replace(y.find("      material"), 0, "      colour: red\n");
    std::string e = error_of(y);
    expect_has(e, {"bad.yaml:6:7", "virtual_object.parts[0].colour: unknown key"});
}

TEST(ExhibitLoader, BadChoiceListsAllowedValues) {
    std::string y = kMinimal;
    y.replace(y.find("type: box"), 9, "type: cube");
    std::string e = error_of(y);
    expect_has(e, {"bad.yaml:9:", "'cube' is not allowed", "box, plane, sphere"});
}

TEST(ExhibitLoader, OutOfRangeNumberIsLocated) {
    std::string y = kMinimal;
    y.replace(y.find("roughness: 0.1"), 14, "roughness: 1.5");
    std::string e = error_of(y);
    expect_has(e, {"bad.yaml:6:", "roughness: 1.5 is out of range [0, 1]"});
}

TEST(ExhibitLoader, SyntaxErrorIsLocated) {
    std::string e = error_of("name: x\nvirtual_object: [unclosed\n");
    EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
}

TEST(ExhibitLoader, MissingMeshFileNamesIt) {
    std::string y = kMinimal;
    y.replace(y.find("{type: sphere, radius: 0.1}"), 27, "{type: file, path: nowhere.obj}");
    std::string e = error_of(y);
    expect_has(e, {"bad.yaml:5:", "nowhere.obj"});
}

TEST(ExhibitLoader, NonIncreasingKeyframesRejected) {
    std::string y = std::string(kMinimal) +
                    "actors:\n  - name: a\n    path: [{t_s: 1}, {t_s: 1}]\n    parts:\n"
                    "      - {name: p, mesh: {type: sphere, radius: 0.1}, texture: {type: constant}}\n";
    std::string e = error_of(y);
    expect_has(e, {"keyframe times must increase", "bad.yaml:13:"});
}


// --- sensor.exposure_steps (the camera's auto-exposure jumps) ---------------------------------

/// kMinimal (10 lines) + a sensor block whose step list starts on line 13.
std::string with_steps(const std::string& steps) {
    return std::string(kMinimal) + "sensor:\n  exposure_steps:\n" + steps;
}

Result<Exhibit> parse_steps(const std::string& steps) { return parse_exhibit(with_steps(steps), "bad.yaml", kExhibits); }

TEST(ExposureSteps, AbsentMeansGainOneEverywhere) {
    auto ex = parse_exhibit(kMinimal, "ok.yaml", kExhibits);
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    EXPECT_TRUE(ex->sensor.exposure_steps.empty());
    for (int c = 0; c < kSideCount; ++c)
        for (double t : {0.0, 1.0, 100.0}) EXPECT_EQ(ex->sensor.exposure_gain(c, t), 1.0f);
}

TEST(ExposureSteps, PiecewiseConstantPerCamera) {
    auto ex = parse_steps("    - {at_s: 2.0, gain: 1.8}\n"
                          "    - {at_s: 3.5, gain: 1.0, cameras: [0, 2]}\n"
                          "    - {at_s: 3.5, gain: 0.5, cameras: [3]}\n");
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    const SensorModel& s = ex->sensor;
    ASSERT_EQ(s.exposure_steps.size(), 3u);
    EXPECT_EQ(s.exposure_steps[1].cameras, (std::vector<int>{0, 2}));
    EXPECT_TRUE(s.exposure_steps[0].cameras.empty());
    for (int c = 0; c < kSideCount; ++c) {
        EXPECT_EQ(s.exposure_gain(c, 0.0), 1.0f) << c;
        EXPECT_EQ(s.exposure_gain(c, 1.999), 1.0f) << c;
        EXPECT_EQ(s.exposure_gain(c, 2.0), 1.8f) << "from at_s on, camera " << c;
        EXPECT_EQ(s.exposure_gain(c, 3.49), 1.8f) << c;
    }
    EXPECT_EQ(s.exposure_gain(0, 3.5), 1.0f);
    EXPECT_EQ(s.exposure_gain(1, 3.5), 1.8f) << "camera 1 is in no later step";
    EXPECT_EQ(s.exposure_gain(2, 10.0), 1.0f);
    EXPECT_EQ(s.exposure_gain(3, 3.5), 0.5f);
    // Frame 60 at 30 Hz is at 2.0 s whatever the rounding of 60 / 30.
    EXPECT_EQ(s.exposure_gain(1, 60 / 30.0), 1.8f);
    EXPECT_EQ(s.exposure_gain(1, 2.0 - 1e-12), 1.8f) << "round-off just below at_s still counts";
}

TEST(ExposureSteps, ScheduleIsPartOfTheContentHash) {
    auto none = parse_exhibit(kMinimal, "a.yaml", kExhibits);
    auto a = parse_steps("    - {at_s: 2.0, gain: 1.8}\n");
    auto b = parse_steps("    - {at_s: 2.0, gain: 1.9}\n");
    auto c = parse_steps("    - {at_s: 2.0, gain: 1.8, cameras: [1]}\n");
    auto a2 = parse_steps("    - {at_s: 2.0, gain: 1.8}\n");
    ASSERT_TRUE(none.ok() && a.ok() && b.ok() && c.ok() && a2.ok());
    EXPECT_NE(none->content_hash, a->content_hash);
    EXPECT_NE(a->content_hash, b->content_hash);
    EXPECT_NE(a->content_hash, c->content_hash);
    EXPECT_EQ(a->content_hash, a2->content_hash);
}

struct BadSteps {
    const char* steps;
    const char* location;  ///< "bad.yaml:line:col"
    const char* message;   ///< a piece of the message: key, allowed, found
};

TEST(ExposureSteps, EveryBadValueIsLocated) {
    const BadSteps cases[] = {
        {"    bright\n", "bad.yaml:13:5", "sensor.exposure_steps: expected a list of {at_s, gain, cameras} (found: 'bright')"},
        {"    - 2.0\n", "bad.yaml:13:7", "sensor.exposure_steps[0]: expected a mapping"},
        {"    - {gain: 1.8}\n", "bad.yaml:13:7", "sensor.exposure_steps[0].at_s: required key missing (a number in [0, 3600])"},
        {"    - {at_s: -1, gain: 1.8}\n", "bad.yaml:13:14", "sensor.exposure_steps[0].at_s: -1 is out of range [0, 3600]"},
        {"    - {at_s: soon, gain: 1.8}\n", "bad.yaml:13:14", "at_s: expected a number in [0, 3600], found 'soon'"},
        {"    - {at_s: 1}\n", "bad.yaml:13:7", "sensor.exposure_steps[0].gain: required key missing (allowed: a number in (0, 16])"},
        {"    - {at_s: 1, gain: 0}\n", "bad.yaml:13:23", "sensor.exposure_steps[0].gain: out of range (allowed: a number in (0, 16], found: '0')"},
        {"    - {at_s: 1, gain: -2}\n", "bad.yaml:13:23", "gain: out of range (allowed: a number in (0, 16], found: '-2')"},
        {"    - {at_s: 1, gain: 16.5}\n", "bad.yaml:13:23", "found: '16.5'"},
        {"    - {at_s: 1, gain: bright}\n", "bad.yaml:13:23", "found: 'bright'"},
        {"    - {at_s: 1, gain: [2]}\n", "bad.yaml:13:23", "found: a list"},
        {"    - {at_s: 1, gain: 2, cameras: [4]}\n", "bad.yaml:13:36",
         "sensor.exposure_steps[0].cameras[0]: not a camera index (allowed: 0, 1, 2, 3, found: '4')"},
        {"    - {at_s: 1, gain: 2, cameras: [0, two]}\n", "bad.yaml:13:39", "cameras[1]: not a camera index (allowed: 0, 1, 2, 3, found: 'two')"},
        {"    - {at_s: 1, gain: 2, cameras: []}\n", "bad.yaml:13:35",
         "sensor.exposure_steps[0].cameras: expected a non-empty list of camera indices (allowed: 0, 1, 2, 3; leave the "
         "key out for every camera), found: an empty list"},
        {"    - {at_s: 1, gain: 2, cameras: 2}\n", "bad.yaml:13:35", "found: '2'"},
        {"    - {at_s: 1, gain: 2, cameras: [1, 1]}\n", "bad.yaml:13:39", "sensor.exposure_steps[0].cameras[1]: camera 1 is listed twice"},
        {"    - {at_s: 1, gain: 2, camera: [1]}\n", "bad.yaml:13:26", "sensor.exposure_steps[0].camera: unknown key (known here: at_s, cameras, gain)"},
        {"    - {at_s: 2, gain: 2}\n    - {at_s: 1.5, gain: 1}\n", "bad.yaml:14:14",
         "sensor.exposure_steps[1].at_s: steps must be sorted by at_s (allowed: >= 2, found: 1.5)"},
        {"    - {at_s: 2, gain: 2, cameras: [0, 1]}\n    - {at_s: 2, gain: 1, cameras: [1]}\n", "bad.yaml:14:14",
         "sensor.exposure_steps[1].at_s: a second step for camera 1 at 2 s (allowed: one step per camera and time, found: two)"},
        {"    - {at_s: 2, gain: 2}\n    - {at_s: 2, gain: 1, cameras: [3]}\n", "bad.yaml:14:14", "a second step for camera 3 at 2 s"},
    };
    for (const BadSteps& c : cases) {
        auto ex = parse_steps(c.steps);
        ASSERT_FALSE(ex.ok()) << c.steps;
        const std::string& e = ex.error().message;
        EXPECT_EQ(e.rfind(std::string(c.location) + ":", 0), 0u) << c.steps << " -> " << e;
        EXPECT_NE(e.find(c.message), std::string::npos) << c.steps << " -> " << e;
    }
}

TEST(ExposureSteps, SameTimeForDisjointCamerasIsAllowed) {
    auto ex = parse_steps("    - {at_s: 2, gain: 2, cameras: [0]}\n    - {at_s: 2, gain: 0.5, cameras: [1, 2]}\n");
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    EXPECT_EQ(ex->sensor.exposure_gain(0, 2.0), 2.0f);
    EXPECT_EQ(ex->sensor.exposure_gain(2, 2.0), 0.5f);
    EXPECT_EQ(ex->sensor.exposure_gain(3, 2.0), 1.0f);
}

TEST(ExposureSteps, BlockStyleAsInTheDocs) {
    auto ex = parse_exhibit(std::string(kMinimal) +
                                "sensor:\n"
                                "  exposure_steps:            # optional\n"
                                "    - at_s: 2.0\n"
                                "      gain: 1.8\n"
                                "    - at_s: 3.5\n"
                                "      gain: 1.0\n"
                                "      cameras: [0, 2]\n",
                            "ok.yaml", kExhibits);
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    EXPECT_EQ(ex->sensor.exposure_gain(1, 5.0), 1.8f);
    EXPECT_EQ(ex->sensor.exposure_gain(2, 5.0), 1.0f);
}


// --- lighting_steps (the room's emission over time) --------------------------------------------

/// kMinimal plus a lamp; the step list starts on line 15.
std::string with_lighting(const std::string& steps) {
    return std::string(kMinimal) +
           "  - name: lamp\n    mesh: {type: sphere, radius: 0.2}\n    texture: {type: constant, color_a: [3, 3, 3]}\n"
           "lighting_steps:\n" + steps;
}

Result<Exhibit> parse_lighting(const std::string& steps) {
    return parse_exhibit(with_lighting(steps), "bad.yaml", kExhibits);
}

TEST(LightingSteps, PiecewiseConstantPerSurface) {
    auto ex = parse_lighting("  - {at_s: 1.0, scale: 0.0, objects: [lamp]}\n"
                             "  - {at_s: 2.0, scale: 2.5, objects: [lamp, room]}\n");
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    // background: pyramid_base, room, lamp
    ASSERT_EQ(ex->background.size(), 3u);
    ASSERT_EQ(ex->lighting_steps.size(), 2u);
    EXPECT_EQ(ex->lighting_steps[1].surfaces, (std::vector<int>{2, 1}));
    EXPECT_EQ(ex->emission_scale(2, 0.5), 1.0f);
    EXPECT_EQ(ex->emission_scale(2, 1.0), 0.0f) << "lamp off from 1 s";
    EXPECT_EQ(ex->emission_scale(1, 1.5), 1.0f) << "the room is not in the first step";
    EXPECT_EQ(ex->emission_scale(1, 2.0), 2.5f);
    EXPECT_EQ(ex->emission_scale(2, 9.0), 2.5f);
    EXPECT_EQ(ex->emission_scale(0, 9.0), 1.0f) << "pyramid_base never named";
    auto plain = parse_exhibit(with_lighting("  - {at_s: 1.0, scale: 0.5, objects: [lamp]}\n"), "a.yaml", kExhibits);
    ASSERT_TRUE(plain.ok());
    EXPECT_NE(plain->content_hash, ex->content_hash) << "the schedule is part of the cache key";
}

TEST(LightingSteps, EveryBadValueIsLocated) {
    const BadSteps cases[] = {
        {"  dim\n", "bad.yaml:15:3", "lighting_steps: expected a list of {at_s, scale, objects} (found: 'dim')"},
        {"  - {scale: 1, objects: [lamp]}\n", "bad.yaml:15:5", "lighting_steps[0].at_s: required key missing"},
        {"  - {at_s: 1, objects: [lamp]}\n", "bad.yaml:15:5", "lighting_steps[0].scale: required key missing (a number in [0, 100])"},
        {"  - {at_s: 1, scale: 101, objects: [lamp]}\n", "bad.yaml:15:22", "lighting_steps[0].scale: 101 is out of range [0, 100]"},
        {"  - {at_s: 1, scale: 1}\n", "bad.yaml:15:5",
         "lighting_steps[0].objects: expected a non-empty list of background surface names (allowed: pyramid_base, "
         "room, lamp), found: nothing"},
        {"  - {at_s: 1, scale: 1, objects: []}\n", "bad.yaml:15:34", "found: an empty list"},
        {"  - {at_s: 1, scale: 1, objects: [lamp, sun]}\n", "bad.yaml:15:41",
         "lighting_steps[0].objects[1]: not a background surface (allowed: pyramid_base, room, lamp, found: 'sun')"},
        {"  - {at_s: 1, scale: 1, objects: [lamp, lamp]}\n", "bad.yaml:15:41", "lighting_steps[0].objects[1]: 'lamp' is listed twice"},
        {"  - {at_s: 1, scale: 1, object: [lamp]}\n", "bad.yaml:15:25", "lighting_steps[0].object: unknown key"},
        {"  - {at_s: 2, scale: 1, objects: [lamp]}\n  - {at_s: 1, scale: 0, objects: [room]}\n", "bad.yaml:16:12",
         "lighting_steps[1].at_s: steps must be sorted by at_s (allowed: >= 2, found: 1)"},
        {"  - {at_s: 2, scale: 1, objects: [lamp]}\n  - {at_s: 2, scale: 0, objects: [room, lamp]}\n", "bad.yaml:16:12",
         "lighting_steps[1].at_s: a second step for 'lamp' at 2 s (allowed: one step per surface and time, found: two)"},
    };
    for (const BadSteps& c : cases) {
        auto ex = parse_lighting(c.steps);
        ASSERT_FALSE(ex.ok()) << c.steps;
        const std::string& e = ex.error().message;
        EXPECT_EQ(e.rfind(std::string(c.location) + ":", 0), 0u) << c.steps << " -> " << e;
        EXPECT_NE(e.find(c.message), std::string::npos) << c.steps << " -> " << e;
    }
}

}  // namespace
}  // namespace holo::scene
