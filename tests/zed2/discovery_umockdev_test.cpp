// Discovery against a mocked sysfs/udev/usbfs (umockdev). libusb enumerates the mocked devices
// through the preload library, so CTest runs this binary under umockdev-wrapper.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <umockdev.h>

#include "shared/zed2/discovery.hpp"

namespace holo::zed2 {
namespace {

std::string read_file(const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

class Testbed : public ::testing::Test {
protected:
    void SetUp() override {
        bed_ = umockdev_testbed_new();
        ASSERT_NE(bed_, nullptr);
        // Only meaningful once a testbed has set $UMOCKDEV_DIR (the preload then redirects /sys).
        ASSERT_TRUE(umockdev_in_mock_environment())
            << "run under umockdev-wrapper (LD_PRELOAD=libumockdev-preload.so.0)";
    }
    void TearDown() override {
        if (bed_) g_object_unref(bed_);
    }
    void load(const std::string& text) {
        GError* err = nullptr;
        ASSERT_TRUE(umockdev_testbed_add_from_string(bed_, text.c_str(), &err))
            << (err ? err->message : "?");
    }
    // A USB device built with the C API: device descriptor only matters for vendor/product.
    void add_usb(const char* name, int bus, int dev, uint16_t vid, uint16_t pid, const char* serial) {
        const std::string parent = "/sys/devices/pci0000:00/0000:00:14.0";
        unsigned char desc[18 + 25] = {0x12, 0x01, 0x00, 0x03, 0xEF, 0x02, 0x01, 0x09,
                                       static_cast<unsigned char>(vid & 0xff), static_cast<unsigned char>(vid >> 8),
                                       static_cast<unsigned char>(pid & 0xff), static_cast<unsigned char>(pid >> 8),
                                       0x00, 0x01, 0x01, 0x02, 0x03, 0x01,
                                       0x09, 0x02, 0x19, 0x00, 0x01, 0x01, 0x00, 0x80, 0x32,
                                       0x09, 0x04, 0x00, 0x00, 0x01, 0xFF, 0x00, 0x00, 0x00,
                                       0x07, 0x05, 0x81, 0x03, 0x10, 0x00, 0x08};
        std::string devname = fmt::format("/dev/bus/usb/{:03}/{:03}", bus, dev);
        std::string busnum = std::to_string(bus), devnum = std::to_string(dev);
        std::string vids = fmt::format("{:04x}", vid), pids = fmt::format("{:04x}", pid);
        gchar* sys = umockdev_testbed_add_device(
            bed_, "usb", name, nullptr, "busnum", busnum.c_str(), "devnum", devnum.c_str(),
            "idVendor", vids.c_str(), "idProduct", pids.c_str(), "serial", serial,
            "bConfigurationValue", "1", "speed", "5000", nullptr, "DEVTYPE", "usb_device",
            "DEVNAME", devname.c_str(), "BUSNUM", fmt::format("{:03}", bus).c_str(), "DEVNUM",
            fmt::format("{:03}", dev).c_str(), nullptr);
        ASSERT_NE(sys, nullptr);
        umockdev_testbed_set_attribute_binary(bed_, sys, "descriptors", desc, sizeof desc);
        sys_paths_[name] = sys;
        g_free(sys);
    }
    void add_video_node(const char* usb_name, const char* node, int index) {
        std::string iface = sys_paths_[usb_name] + "/" + usb_name + ":1.0";
        gchar* ifs = umockdev_testbed_add_device(bed_, "usb", (std::string(usb_name) + ":1.0").c_str(),
                                                 sys_paths_[usb_name].c_str(), "bInterfaceClass", "0e",
                                                 nullptr, "DEVTYPE", "usb_interface", nullptr);
        ASSERT_NE(ifs, nullptr);
        std::string idx = std::to_string(index);
        gchar* v = umockdev_testbed_add_device(bed_, "video4linux", node, ifs, "index", idx.c_str(),
                                               nullptr, "DEVNAME", (std::string("/dev/") + node).c_str(),
                                               nullptr);
        ASSERT_NE(v, nullptr);
        g_free(v);
        g_free(ifs);
    }
    UMockdevTestbed* bed_ = nullptr;
    std::map<std::string, std::string> sys_paths_;
};

TEST_F(Testbed, HandWrittenZed2IsEnumeratedPairedAndMapped) {
    load(read_file(HOLO_SOURCE_DIR "/tests/zed2/data/zed2_usb.umockdev"));
    auto cams = discover("/sys");
    ASSERT_TRUE(cams.ok()) << cams.error().message;
    ASSERT_EQ(cams->size(), 1u) << "the Logitech receiver must be ignored";
    const Zed2Camera& c = cams->front();
    EXPECT_EQ(c.model, Model::kZed2);
    EXPECT_EQ(c.serial, "28345671");
    EXPECT_EQ(c.video.port_path, "2-1");
    EXPECT_EQ(c.video.bus, 2);
    ASSERT_TRUE(c.sensors.has_value());
    EXPECT_EQ(c.sensors->product, kZed2Sensors);
    EXPECT_EQ(c.sensors->port_path, "1-3");   // the MCU sits on the USB 2 bus, paired by serial
    EXPECT_EQ(c.video_node, "/dev/video0");   // capture node (index 0), not the metadata node
    auto sel = select_camera(*cams, "28345671");
    ASSERT_TRUE(sel.ok()) << sel.error().message;
    EXPECT_EQ(sel->video_node, "/dev/video0");
}

// The CLI in a child process inherits $UMOCKDEV_DIR and the preload, so it sees this testbed.
TEST_F(Testbed, CliListsTheCamera) {
    load(read_file(HOLO_SOURCE_DIR "/tests/zed2/data/zed2_usb.umockdev"));
    setenv("HOLO_ZED_SETTINGS", HOLO_SOURCE_DIR "/tests/zed2/data", 1);
    const std::string cmd = std::string(HOLO_BINARY_DIR) + "/bin/holo-zed2 list";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    char buf[512];
    while (fgets(buf, sizeof buf, p)) out += buf;
    EXPECT_EQ(pclose(p), 0) << out;
    EXPECT_NE(out.find("ZED2 serial 28345671 video usb 2-1 sensors usb 1-3 node /dev/video0 calibration "),
              std::string::npos) << out;
    EXPECT_NE(out.find("SN28345671.conf"), std::string::npos) << out;
}

TEST_F(Testbed, TwoZed2iChosenBySerial) {
    add_usb("2-1", 2, 2, kStereolabsVendor, kZed2iVideo, "31000001");
    add_usb("1-1", 1, 2, kStereolabsVendor, kZed2iSensors, "31000001");
    add_usb("2-2", 2, 3, kStereolabsVendor, kZed2iVideo, "31000002");
    add_usb("1-2", 1, 3, kStereolabsVendor, kZed2iSensors, "31000002");
    add_usb("1-5", 1, 6, 0x8087, 0x0026, "");  // Bluetooth: not a camera
    add_video_node("2-1", "video2", 0);
    add_video_node("2-2", "video4", 0);
    auto cams = discover("/sys");
    ASSERT_TRUE(cams.ok()) << cams.error().message;
    ASSERT_EQ(cams->size(), 2u);
    for (const auto& c : *cams) {
        EXPECT_EQ(c.model, Model::kZed2i);
        ASSERT_TRUE(c.sensors.has_value());
        EXPECT_EQ(c.sensors->serial, c.serial);
    }
    auto b = select_camera(*cams, "31000002");
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_EQ(b->video_node, "/dev/video4");
    EXPECT_EQ(b->video.port_path, "2-2");
    auto none = select_camera(*cams, "99");
    ASSERT_FALSE(none.ok());
    EXPECT_NE(none.error().message.find("31000001"), std::string::npos) << none.error().message;
    auto ambiguous = select_camera(*cams, "");
    ASSERT_FALSE(ambiguous.ok());
    EXPECT_NE(ambiguous.error().message.find("serial"), std::string::npos);
}

TEST_F(Testbed, NoDeviceGivesClearError) {
    auto cams = discover("/sys");
    ASSERT_TRUE(cams.ok()) << cams.error().message;
    EXPECT_TRUE(cams->empty());
    auto sel = select_camera(*cams, "");
    ASSERT_FALSE(sel.ok());
    EXPECT_NE(sel.error().message.find("no ZED2/ZED2i on USB"), std::string::npos) << sel.error().message;
}

TEST_F(Testbed, UnrelatedDeviceOnlyIsNotACamera) {
    add_usb("1-4", 1, 5, 0x046d, 0xc52b, "");
    auto cams = discover("/sys");
    ASSERT_TRUE(cams.ok()) << cams.error().message;
    EXPECT_TRUE(cams->empty());
}

TEST_F(Testbed, CameraWithoutVideoNodeIsReported) {
    add_usb("2-1", 2, 2, kStereolabsVendor, kZed2Video, "28000001");
    auto cams = discover("/sys");
    ASSERT_TRUE(cams.ok()) << cams.error().message;
    ASSERT_EQ(cams->size(), 1u);
    EXPECT_TRUE(cams->front().video_node.empty());
    auto sel = select_camera(*cams, "28000001");
    ASSERT_FALSE(sel.ok());
    EXPECT_NE(sel.error().message.find("uvcvideo"), std::string::npos) << sel.error().message;
}

}  // namespace
}  // namespace holo::zed2
