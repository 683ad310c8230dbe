// Which camera sees which actor (shared/synth/coverage.hpp, `holo scene actors`): the coverage
// count is exact on a built scene, and in every shipped exhibit the held object and the second
// actor stay in their facing camera's view over the whole timeline (docs/exhibits.md's table).

#include <gtest/gtest.h>

#include "shared/synth/coverage.hpp"
#include "shared/synth/renderer.hpp"
#include "tests/scene/test_scenes.hpp"

namespace holo::synth {
namespace {

const std::filesystem::path kExhibits = std::filesystem::path(HOLO_SOURCE_DIR) / "configs/exhibits";

TEST(ActorCoverage, CountsTheNearestPartPerPixel) {
    // Camera at the origin looking along +x; actor 0 is a 2 x 2 m wall of two halves 1 m ahead
    // (part 0 left, y > 0; part 1 right), then it moves behind the camera.
    scene::Exhibit ex;
    ex.name = "coverage";
    scene::Actor a;
    a.name = "wall";
    const glm::mat4 face_camera = scene::Pose{{0, 0, 0}, {0, -90, 0}}.matrix();  // plane normal -x
    a.parts.push_back(scene::testing::surface("left", scene::make_plane({2.0f, 1.0f}),
                                              scene::Pose{{0, 0.5f, 0}}.matrix() * face_camera,
                                              scene::testing::constant({1, 0, 0})));
    a.parts.push_back(scene::testing::surface("right", scene::make_plane({2.0f, 1.0f}),
                                              scene::Pose{{0, -0.5f, 0}}.matrix() * face_camera,
                                              scene::testing::constant({0, 1, 0})));
    a.path = {{0.0, {1.0f, 0, 0}, 0.0f}, {1.0, {-1.0f, 0, 0}, 0.0f}};
    ex.actors.push_back(std::move(a));
    auto rs = scene::RayScene::build(ex, {.background = true, .actors = true, .object = false});
    ASSERT_TRUE(rs.ok()) << rs.error().message;
    // 60 x 40 degrees: the wall (+-45 degrees at 1 m) fills the image; the halves split it at u = w/2.
    msgs::CameraInfo cam = scene::testing::test_camera({0, 0, 0}, {1, 0, 0}, 60, 40, 60.0f, 40.0f);
    ActorCoverage c = actor_coverage(**rs, cam, 2);
    ASSERT_EQ(c.pixels.size(), 1u);
    ASSERT_EQ(c.pixels[0].size(), 2u);
    EXPECT_EQ(c.total, 2400);
    EXPECT_EQ(c.pixels[0][0], 1200) << "image x right = world -y: the left half (y > 0) is the left image half";
    EXPECT_EQ(c.pixels[0][1], 1200);
    EXPECT_EQ(c.actor_pixels(0), 2400);
    (*rs)->set_time(1.0);  // behind the camera
    EXPECT_EQ(actor_coverage(**rs, cam, 2).actor_pixels(0), 0);
    // A quarter-resolution camera keeps the field of view.
    msgs::CameraInfo q = scaled_camera(cam, 0.25);
    EXPECT_EQ(q.width, 15u);
    EXPECT_EQ(q.height, 10u);
    EXPECT_NEAR(q.width / (2 * q.fx), cam.width / (2 * cam.fx), 1e-9);
}

struct Facing {
    const char* exhibit;
    const char* actor;
    const char* part;  ///< "" = the whole actor
    int camera;
};

/// The moving foreground each exhibit is designed around (configs/exhibits/*.yaml's comments).
const Facing kFacing[] = {
    {"living_room", "visitor", "book", 0}, {"living_room", "ball", "", 1},
    {"kitchen", "visitor", "yellow_bag", 3}, {"kitchen", "apple", "", 0},
    {"gallery", "visitor", "green_bag", 2}, {"gallery", "orange_ball", "", 3},
};

TEST(ActorCoverage, ShippedExhibitsKeepTheirForegroundInTheFacingCamera) {
    for (const Facing& f : kFacing) {
        auto ex = scene::load_exhibit(kExhibits / (std::string(f.exhibit) + ".yaml"));
        ASSERT_TRUE(ex.ok()) << ex.error().message;
        auto rs = camera_scene(*ex);
        ASSERT_TRUE(rs.ok()) << rs.error().message;
        int ai = -1, pi = -1;
        for (size_t i = 0; i < ex->actors.size(); ++i)
            if (ex->actors[i].name == f.actor) ai = static_cast<int>(i);
        ASSERT_GE(ai, 0) << f.exhibit << " has an actor " << f.actor;
        for (size_t p = 0; p < ex->actors[ai].parts.size(); ++p)
            if (ex->actors[ai].parts[p].name == f.part) pi = static_cast<int>(p);
        ASSERT_TRUE(*f.part == 0 || pi >= 0) << f.exhibit << "/" << f.actor << " has a part " << f.part;
        const msgs::CameraInfo cam = scaled_camera(ex->camera_info(f.camera), 0.25);
        const int frames = ex->timeline.frame_count();
        for (int s = 0; s < 8; ++s) {
            const int k = s * frames / 8;
            (*rs)->set_time(ex->timeline.frame_time(k));
            ActorCoverage c = actor_coverage(**rs, cam, 2);
            const long px = pi >= 0 ? c.pixels[ai][pi] : c.actor_pixels(static_cast<size_t>(ai));
            EXPECT_GE(px, 20) << f.exhibit << " " << f.actor << " " << f.part << " in cam" << f.camera << " at frame "
                              << k << " (of " << c.total << " px)";
        }
    }
}

}  // namespace
}  // namespace holo::synth
