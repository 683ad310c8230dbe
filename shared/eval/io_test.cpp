// File helpers and the HdrViews extraction, on real files in a temporary directory.
#include "shared/eval/io.hpp"
#include "shared/eval/views.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace holo::eval {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
    fs::path p = fs::temp_directory_path() / ("holo_eval_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

TEST(Exr, RoundTripIsExactAndChannelsAreNamed) {
    fs::path dir = temp_dir("exr");
    cv::Mat rgb(3, 5, CV_32FC3);
    cv::randu(rgb, -2.0, 40.0);
    ASSERT_TRUE(write_exr_rgb(dir / "sub" / "a.exr", rgb));
    auto back = read_exr_rgb(dir / "sub" / "a.exr");
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(cv::norm(*back, rgb, cv::NORM_INF), 0.0);
    cv::Mat z(3, 5, CV_32FC1, cv::Scalar(1.25));
    ASSERT_TRUE(write_exr_channel(dir / "z.exr", z, "Z"));
    auto zb = read_exr_channel(dir / "z.exr", "Z");
    ASSERT_TRUE(zb);
    EXPECT_EQ(zb->at<float>(2, 4), 1.25f);
    auto missing = read_exr_rgb(dir / "z.exr");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("no channel 'R' (has: Z)"), std::string::npos)
        << missing.error().message;
    EXPECT_FALSE(read_exr_rgb(dir / "nope.exr"));
    fs::remove_all(dir);
}

TEST(Png, WritesRgbOrder) {
    fs::path dir = temp_dir("png");
    cv::Mat img(2, 2, CV_8UC3, cv::Scalar(255, 0, 0));  // red in RGB order
    ASSERT_TRUE(write_png(dir / "r.png", img));
    cv::Mat bgr = cv::imread((dir / "r.png").string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(bgr.empty());
    EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));
    fs::remove_all(dir);
}

TEST(Csv, QuotesAndWritesAtomically) {
    CsvTable t({"name", "value"});
    t.add_row({"plain", "1"});
    t.add_row({"a,b", "say \"hi\""});
    EXPECT_EQ(t.str(), "name,value\nplain,1\n\"a,b\",\"say \"\"hi\"\"\"\n");
    fs::path dir = temp_dir("csv");
    ASSERT_TRUE(write_text_file(dir / "t.csv", t.str()));
    std::ifstream f(dir / "t.csv");
    std::stringstream ss;
    ss << f.rdbuf();
    EXPECT_EQ(ss.str(), t.str());
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1)
        << "the temporary file is renamed into place, none is left";
    fs::remove_all(dir);
}

TEST(Markdown, TableAndNumbers) {
    EXPECT_EQ(num(0.012345, 3), "0.0123");
    EXPECT_EQ(num(NAN), "n/a");
    std::string md = markdown_table({"a", "b"}, {{"x|y", "1"}});
    EXPECT_EQ(md, "| a | b |\n| --- | ---: |\n| x\\|y | 1 |\n");
}

std::vector<std::byte> make_views(uint32_t w, uint32_t h) {
    msgs::HdrViews m{};
    size_t size = msgs::hdr_views_size(w, h, &m);
    std::vector<std::byte> buf(size);
    m.header.seq = 7;
    m.method = 1;
    for (int k = 0; k < msgs::kViewCount; ++k)
        for (uint32_t v = 0; v < h; ++v) {
            float* row = msgs::plane_row<float>(buf.data(), m.views[k], v);
            uint8_t* cov = msgs::plane_row<uint8_t>(buf.data(), m.coverage[k], v);
            for (uint32_t u = 0; u < w; ++u) {
                row[3 * u + 0] = float(k);
                row[3 * u + 1] = float(u);
                row[3 * u + 2] = float(v);
                cov[u] = u % 2 ? 255 : 0;
            }
        }
    std::memcpy(buf.data(), &m, sizeof(m));
    return buf;
}

TEST(Views, ExtractsPlanesAndDigestSeesOneBit) {
    auto buf = make_views(6, 4);
    auto vs = views_from_message(buf.data(), buf.size());
    ASSERT_TRUE(vs) << vs.error().message;
    EXPECT_EQ(vs->seq, 7u);
    EXPECT_EQ(vs->method, 1u);
    EXPECT_EQ(vs->radiance[2].at<cv::Vec3f>(3, 5), cv::Vec3f(2, 5, 3));
    EXPECT_EQ(vs->coverage[1].at<uint8_t>(0, 1), 255);
    const uint64_t d0 = views_digest(*vs);
    auto same = views_from_message(buf.data(), buf.size());
    EXPECT_EQ(views_digest(*same), d0);
    EXPECT_EQ(max_abs_difference(*vs, *same), 0.0);
    // Flip the lowest mantissa bit of one float of view 3.
    msgs::HdrViews m;
    std::memcpy(&m, buf.data(), sizeof(m));
    auto* p = reinterpret_cast<uint8_t*>(msgs::plane_row<float>(buf.data(), m.views[3], 2));
    p[0] ^= 1;
    auto flipped = views_from_message(buf.data(), buf.size());
    EXPECT_NE(views_digest(*flipped), d0);
    EXPECT_GT(max_abs_difference(*vs, *flipped), 0.0);
}

TEST(Views, RejectsTruncatedMessage) {
    auto buf = make_views(6, 4);
    auto r = views_from_message(buf.data(), buf.size() - 64);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("outside"), std::string::npos) << r.error().message;
    EXPECT_FALSE(views_from_message(buf.data(), 10));
}

}  // namespace
}  // namespace holo::eval
