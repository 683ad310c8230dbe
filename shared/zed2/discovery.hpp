#pragma once
// Finding ZED2 / ZED2i cameras without the Stereolabs SDK.
//
// A ZED2 shows up as two USB devices behind the camera's internal hub: the UVC video device
// (Stereolabs vendor 0x2b03, product 0xf780; ZED2i 0xf880) and the sensor MCU (IMU, barometer,
// magnetometer; 0xf781 / 0xf881). Both report the camera's serial number, which pairs them.
// libusb enumerates the devices; the serial number, and the V4L2 node of the video device, come
// from sysfs (/sys/bus/usb/devices/<bus>-<port.path>/serial and
// /sys/class/video4linux/videoN/device -> that USB device's interface), which needs no permission
// on /dev/bus/usb. Under umockdev the same code runs against a mocked sysfs.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::zed2 {

inline constexpr uint16_t kStereolabsVendor = 0x2b03;
inline constexpr uint16_t kZed2Video = 0xf780;
inline constexpr uint16_t kZed2Sensors = 0xf781;
inline constexpr uint16_t kZed2iVideo = 0xf880;
inline constexpr uint16_t kZed2iSensors = 0xf881;

enum class Model { kZed2, kZed2i };
std::string_view model_name(Model m);

/// One USB device as enumerated (the input of pairing; tests build these by hand).
struct UsbDevice {
    uint16_t vendor = 0;
    uint16_t product = 0;
    int bus = 0;
    int address = 0;
    std::string port_path;   ///< sysfs name, "<bus>-<port>[.<port>...]", e.g. "1-2.1"
    std::string serial;      ///< iSerialNumber; empty when unreadable
};

/// One camera: its video and sensor devices paired, and the V4L2 node of the video device.
struct Zed2Camera {
    Model model = Model::kZed2;
    std::string serial;
    UsbDevice video;
    std::optional<UsbDevice> sensors;   ///< absent if the MCU did not enumerate (camera still usable)
    std::string video_node;             ///< "/dev/video0"; empty when no V4L2 node maps to the device
};

/// Pairs video and sensor devices of Stereolabs cameras by serial number; other devices are
/// ignored. A video device without a readable serial pairs with the sensor device behind the same
/// hub (same port path up to the last port). Pure.
std::vector<Zed2Camera> pair_devices(const std::vector<UsbDevice>& devices);

/// Fills video_node of each camera from <sysfs_root>/class/video4linux/video*/device (a link to a
/// USB interface directory whose parent is the USB device <port_path>). When a device has several
/// nodes (capture and metadata) the one with the lowest "index" attribute is the capture node.
void map_video_nodes(std::vector<Zed2Camera>& cameras, const std::string& sysfs_root = "/sys");

/// Enumerates USB devices with libusb (vendor/product/bus/address/port path) and reads serials
/// from sysfs, falling back to the string descriptor when sysfs has none.
Result<std::vector<UsbDevice>> enumerate_usb(const std::string& sysfs_root = "/sys");

/// enumerate_usb + pair_devices + map_video_nodes. An empty list is not an error here.
Result<std::vector<Zed2Camera>> discover(const std::string& sysfs_root = "/sys");

/// The camera with this serial (or the only one when `serial` is empty). Errors: no camera
/// ("no ZED2/ZED2i on USB ..."), several and no serial given (lists them), serial not found
/// (lists the ones present), camera without a V4L2 node (driver / permissions hint).
Result<Zed2Camera> select_camera(const std::vector<Zed2Camera>& cameras, std::string_view serial);

}  // namespace holo::zed2
