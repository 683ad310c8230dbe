// PNG files of shared/synth/image_io (libpng): what is written reads back bit for bit, in RGB
// channel order, and a file that is not a PNG is an error naming it.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>

#include "shared/synth/image_io.hpp"

namespace holo::synth {
namespace {

namespace fs = std::filesystem;

class PngFiles : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("holo_png_test_" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST_F(PngFiles, RgbRoundTripsBitForBitInRgbOrder) {
    cv::Mat img(37, 53, CV_8UC3);
    cv::randu(img, 0, 256);
    img.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 0, 0);  // red first: RGB order, not BGR
    ASSERT_TRUE(write_png(dir_ / "c.png", img).ok());
    char magic[8] = {};
    std::ifstream(dir_ / "c.png", std::ios::binary).read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
    auto back = read_png(dir_ / "c.png");
    ASSERT_TRUE(back.ok()) << back.error().message;
    ASSERT_EQ(back->type(), CV_8UC3);
    ASSERT_EQ(back->size(), img.size());
    EXPECT_EQ(cv::norm(*back, img, cv::NORM_INF), 0.0);
    EXPECT_EQ(back->at<cv::Vec3b>(0, 0), cv::Vec3b(255, 0, 0));
}

TEST_F(PngFiles, GreyAndARegionOfALargerImageRoundTrip) {
    cv::Mat big(64, 64, CV_8UC1);
    cv::randu(big, 0, 256);
    const cv::Mat roi = big(cv::Rect(5, 7, 31, 20));  // rows not contiguous
    ASSERT_TRUE(write_png(dir_ / "g.png", roi).ok());
    auto back = read_png(dir_ / "g.png", true);
    ASSERT_TRUE(back.ok()) << back.error().message;
    ASSERT_EQ(back->type(), CV_8UC1);
    EXPECT_EQ(cv::norm(*back, roi, cv::NORM_INF), 0.0);
}

TEST_F(PngFiles, ANonPngFileAndAWrongTypeAreErrorsNamingTheFile) {
    std::ofstream(dir_ / "x.png") << "not a png";
    auto r = read_png(dir_ / "x.png");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("x.png"), std::string::npos) << r.error().message;
    auto missing = read_png(dir_ / "missing.png");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("missing.png"), std::string::npos);
    auto w = write_png(dir_ / "f.png", cv::Mat(4, 4, CV_32FC3, cv::Scalar(0.5f)));
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.error().message.find("f.png"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir_ / "f.png"));
}

}  // namespace
}  // namespace holo::synth
