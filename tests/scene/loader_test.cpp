// Exhibit files: the shipped exhibits load, and bad files fail with file:line:col and the key.

#include <gtest/gtest.h>

#include "shared/scene/scene.hpp"

namespace holo::scene {
namespace {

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
    EXPECT_NE(e.find("bad.yaml:6:7"), std::string::npos) << e;
    EXPECT_NE(e.find("virtual_object.parts[0].colour: unknown key"), std::string::npos) << e;
}

TEST(ExhibitLoader, BadChoiceListsAllowedValues) {
    std::string y = kMinimal;
    y.replace(y.find("type: box"), 9, "type: cube");
    std::string e = error_of(y);
    EXPECT_NE(e.find("bad.yaml:9:"), std::string::npos) << e;
    EXPECT_NE(e.find("'cube' is not allowed"), std::string::npos) << e;
    EXPECT_NE(e.find("box, plane, sphere"), std::string::npos) << e;
}

TEST(ExhibitLoader, OutOfRangeNumberIsLocated) {
    std::string y = kMinimal;
    y.replace(y.find("roughness: 0.1"), 14, "roughness: 1.5");
    std::string e = error_of(y);
    EXPECT_NE(e.find("bad.yaml:6:"), std::string::npos) << e;
    EXPECT_NE(e.find("roughness: 1.5 is out of range [0, 1]"), std::string::npos) << e;
}

TEST(ExhibitLoader, SyntaxErrorIsLocated) {
    std::string e = error_of("name: x\nvirtual_object: [unclosed\n");
    EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
}

TEST(ExhibitLoader, MissingMeshFileNamesIt) {
    std::string y = kMinimal;
    y.replace(y.find("{type: sphere, radius: 0.1}"), 27, "{type: file, path: nowhere.obj}");
    std::string e = error_of(y);
    EXPECT_NE(e.find("bad.yaml:5:"), std::string::npos) << e;
    EXPECT_NE(e.find("nowhere.obj"), std::string::npos) << e;
}

TEST(ExhibitLoader, NonIncreasingKeyframesRejected) {
    std::string y = std::string(kMinimal) +
                    "actors:\n  - name: a\n    path: [{t_s: 1}, {t_s: 1}]\n    parts:\n"
                    "      - {name: p, mesh: {type: sphere, radius: 0.1}, texture: {type: constant}}\n";
    std::string e = error_of(y);
    EXPECT_NE(e.find("keyframe times must increase"), std::string::npos) << e;
    EXPECT_NE(e.find("bad.yaml:13:"), std::string::npos) << e;
}

}  // namespace
}  // namespace holo::scene
