// The exhibit's optional `calibration:` key: resolved against the exhibit file's directory, left
// out of the content hash (recalibrating must not invalidate rendered-frame caches), and the
// shipped exhibits point at configs/calibration/<name>.yaml.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "shared/scene/scene.hpp"

namespace holo::scene {
namespace {

namespace fs = std::filesystem;

const char* kBase = R"(name: keytest
virtual_object:
  name: ball
  parts:
    - {name: body, mesh: {type: sphere, radius: 0.05}, material: {f0: [0.9, 0.9, 0.9], roughness: 0.2}}
background:
  - {name: room, mesh: {type: box, size: [4, 4, 3], inward: true}, texture: {type: constant, color_a: [0.5, 0.5, 0.5]}}
)";

TEST(ExhibitCalibrationKey, ResolvedAndNotHashed) {
    auto plain = parse_exhibit(kBase, "keytest.yaml", "/exhibits/dir");
    ASSERT_TRUE(plain.ok()) << plain.error().message;
    EXPECT_TRUE(plain->calibration.empty());
    auto with = parse_exhibit(std::string(kBase) + "calibration: ../calibration/keytest.yaml\n", "keytest.yaml",
                              "/exhibits/dir");
    ASSERT_TRUE(with.ok()) << with.error().message;
    EXPECT_EQ(with->calibration, fs::path("/exhibits/calibration/keytest.yaml"));
    EXPECT_EQ(with->content_hash, plain->content_hash);
    // Anywhere in the file, absolute paths kept as they are.
    auto first = parse_exhibit(std::string("calibration: /abs/cal.yaml\n") + kBase, "keytest.yaml", "/exhibits/dir");
    ASSERT_TRUE(first.ok()) << first.error().message;
    EXPECT_EQ(first->calibration, fs::path("/abs/cal.yaml"));
    EXPECT_EQ(first->content_hash, plain->content_hash);
    // Everything else still counts.
    auto other = parse_exhibit(std::string(kBase) + "timeline: {duration_s: 2}\n", "keytest.yaml", "/exhibits/dir");
    ASSERT_TRUE(other.ok());
    EXPECT_NE(other->content_hash, plain->content_hash);
}

TEST(ExhibitCalibrationKey, WrongTypeIsLocated) {
    auto bad = parse_exhibit(std::string(kBase) + "calibration: [a, b]\n", "keytest.yaml", "/x");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("keytest.yaml:8:"), std::string::npos) << bad.error().message;
    EXPECT_NE(bad.error().message.find("calibration"), std::string::npos) << bad.error().message;
}

TEST(ExhibitCalibrationKey, ShippedExhibitsReferenceTheirCalibrationFile) {
    const fs::path dir = fs::path(HOLO_SOURCE_DIR) / "configs/exhibits";
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".yaml") continue;
        auto ex = load_exhibit(e.path());
        ASSERT_TRUE(ex.ok()) << ex.error().message;
        EXPECT_EQ(fs::weakly_canonical(ex->calibration),
                  fs::weakly_canonical(fs::path(HOLO_SOURCE_DIR) / "configs/calibration" / (ex->name + ".yaml")))
            << e.path();
        ++n;
    }
    EXPECT_GE(n, 3);
}

}  // namespace
}  // namespace holo::scene
