#include "shared/zed2/discovery.hpp"

#include <dirent.h>
#include <limits.h>
#include <stdlib.h>

#include <algorithm>
#include <fstream>
#include <map>

#include <libusb-1.0/libusb.h>

namespace holo::zed2 {

namespace {

bool is_video(uint16_t pid) { return pid == kZed2Video || pid == kZed2iVideo; }
bool is_sensors(uint16_t pid) { return pid == kZed2Sensors || pid == kZed2iSensors; }

std::string read_attr(const std::string& path) {
    std::ifstream in(path);
    std::string s;
    if (!in || !std::getline(in, s)) return {};
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    return s;
}

// "1-2.1" -> "1-2": the hub a device sits behind.
std::string parent_port(const std::string& port_path) {
    size_t dot = port_path.rfind('.');
    return dot == std::string::npos ? std::string{} : port_path.substr(0, dot);
}

std::vector<std::string> split_path(const std::string& p) {
    std::vector<std::string> out;
    size_t at = 0;
    while (at < p.size()) {
        size_t end = p.find('/', at);
        if (end == std::string::npos) end = p.size();
        if (end > at) out.push_back(p.substr(at, end - at));
        at = end + 1;
    }
    return out;
}

// True when a resolved sysfs path lies inside an interface of the USB device `port_path`
// (".../1-2/1-2:1.0/..."), not merely below it (a device behind the hub 1-2 is "1-2/1-2.1/...").
bool path_in_device(const std::string& resolved, const std::string& port_path) {
    auto parts = split_path(resolved);
    for (size_t i = 0; i + 1 < parts.size(); ++i)
        if (parts[i] == port_path && parts[i + 1].rfind(port_path + ":", 0) == 0) return true;
    return false;
}

std::string resolve(const std::string& path) {
    char buf[PATH_MAX];
    if (::realpath(path.c_str(), buf) == nullptr) return {};
    return buf;
}

}  // namespace

std::string_view model_name(Model m) { return m == Model::kZed2 ? "ZED2" : "ZED2i"; }

std::vector<Zed2Camera> pair_devices(const std::vector<UsbDevice>& devices) {
    std::vector<Zed2Camera> cameras;
    std::vector<const UsbDevice*> sensors;
    for (const auto& d : devices) {
        if (d.vendor != kStereolabsVendor) continue;
        if (is_sensors(d.product)) sensors.push_back(&d);
    }
    std::vector<bool> used(sensors.size(), false);
    for (const auto& d : devices) {
        if (d.vendor != kStereolabsVendor || !is_video(d.product)) continue;
        Zed2Camera c;
        c.model = d.product == kZed2Video ? Model::kZed2 : Model::kZed2i;
        c.video = d;
        c.serial = d.serial;
        const uint16_t want = d.product == kZed2Video ? kZed2Sensors : kZed2iSensors;
        auto pick = [&](auto&& match) {
            for (size_t i = 0; i < sensors.size(); ++i)
                if (!used[i] && sensors[i]->product == want && match(*sensors[i])) {
                    used[i] = true;
                    c.sensors = *sensors[i];
                    return true;
                }
            return false;
        };
        bool paired = !d.serial.empty() &&
                      pick([&](const UsbDevice& s) { return s.serial == d.serial; });
        if (!paired && !parent_port(d.port_path).empty())
            pick([&](const UsbDevice& s) {
                return s.bus == d.bus && parent_port(s.port_path) == parent_port(d.port_path) &&
                       (d.serial.empty() || s.serial.empty());
            });
        if (c.serial.empty() && c.sensors) c.serial = c.sensors->serial;
        cameras.push_back(std::move(c));
    }
    std::sort(cameras.begin(), cameras.end(),
              [](const Zed2Camera& a, const Zed2Camera& b) { return a.serial < b.serial; });
    return cameras;
}

void map_video_nodes(std::vector<Zed2Camera>& cameras, const std::string& sysfs_root) {
    const std::string cls = sysfs_root + "/class/video4linux";
    std::vector<std::pair<std::string, std::string>> nodes;  // name, resolved device path
    if (DIR* dir = ::opendir(cls.c_str())) {
        while (dirent* e = ::readdir(dir)) {
            std::string name = e->d_name;
            if (name.rfind("video", 0) != 0) continue;
            std::string dev = resolve(cls + "/" + name + "/device");
            // Without a device link (some mocks), the class entry itself lives below the interface.
            if (dev.empty()) dev = resolve(cls + "/" + name);
            nodes.emplace_back(name, dev);
        }
        ::closedir(dir);
    }
    for (auto& c : cameras) {
        int best_index = INT_MAX;
        std::string best_name;
        for (const auto& [name, dev] : nodes) {
            if (!path_in_device(dev + "/", c.video.port_path)) continue;
            std::string idx = read_attr(cls + "/" + name + "/index");
            int index = idx.empty() ? 0 : std::atoi(idx.c_str());
            if (index < best_index || (index == best_index && name < best_name)) {
                best_index = index;
                best_name = name;
            }
        }
        c.video_node = best_name.empty() ? std::string{} : "/dev/" + best_name;
    }
}

Result<std::vector<UsbDevice>> enumerate_usb(const std::string& sysfs_root) {
    libusb_context* ctx = nullptr;
    if (int rc = libusb_init(&ctx); rc != 0)
        return make_error("libusb_init failed: {} (is usbfs mounted at /dev/bus/usb?)", libusb_error_name(rc));
    libusb_device** list = nullptr;
    ssize_t n = libusb_get_device_list(ctx, &list);
    if (n < 0) {
        libusb_exit(ctx);
        return make_error("libusb_get_device_list failed: {}", libusb_error_name(static_cast<int>(n)));
    }
    std::vector<UsbDevice> out;
    for (ssize_t i = 0; i < n; ++i) {
        libusb_device* dev = list[i];
        libusb_device_descriptor desc{};
        if (libusb_get_device_descriptor(dev, &desc) != 0) continue;
        UsbDevice d;
        d.vendor = desc.idVendor;
        d.product = desc.idProduct;
        d.bus = libusb_get_bus_number(dev);
        d.address = libusb_get_device_address(dev);
        uint8_t ports[8];
        int np = libusb_get_port_numbers(dev, ports, 8);
        if (np <= 0) continue;  // root hub
        d.port_path = std::to_string(d.bus) + "-";
        for (int p = 0; p < np; ++p) d.port_path += (p ? "." : "") + std::to_string(ports[p]);
        if (d.vendor == kStereolabsVendor) {
            d.serial = read_attr(sysfs_root + "/bus/usb/devices/" + d.port_path + "/serial");
            if (d.serial.empty() && desc.iSerialNumber != 0) {
                // Needs rw access to /dev/bus/usb/BBB/DDD; a failure leaves the serial empty and
                // pairing falls back to the hub topology.
                libusb_device_handle* h = nullptr;
                if (libusb_open(dev, &h) == 0) {
                    unsigned char buf[128];
                    int len = libusb_get_string_descriptor_ascii(h, desc.iSerialNumber, buf, sizeof buf);
                    if (len > 0) d.serial.assign(reinterpret_cast<char*>(buf), static_cast<size_t>(len));
                    libusb_close(h);
                }
            }
        }
        out.push_back(std::move(d));
    }
    libusb_free_device_list(list, 1);
    libusb_exit(ctx);
    return out;
}

Result<std::vector<Zed2Camera>> discover(const std::string& sysfs_root) {
    auto usb = enumerate_usb(sysfs_root);
    if (!usb) return usb.error();
    auto cameras = pair_devices(*usb);
    map_video_nodes(cameras, sysfs_root);
    return cameras;
}

Result<Zed2Camera> select_camera(const std::vector<Zed2Camera>& cameras, std::string_view serial) {
    auto describe = [&] {
        std::string s;
        for (const auto& c : cameras)
            s += fmt::format("{}{} SN{} at usb {}", s.empty() ? "" : ", ", model_name(c.model),
                             c.serial.empty() ? "?" : c.serial, c.video.port_path);
        return s;
    };
    if (cameras.empty())
        return make_error("no ZED2/ZED2i on USB (looked for vendor 2b03, products f780/f880): "
                          "is the camera plugged into a USB 3 port?");
    const Zed2Camera* found = nullptr;
    if (serial.empty()) {
        if (cameras.size() > 1)
            return make_error("{} ZED cameras found ({}); choose one with its serial number",
                              cameras.size(), describe());
        found = &cameras.front();
    } else {
        for (const auto& c : cameras)
            if (c.serial == serial) found = &c;
        if (!found)
            return make_error("no ZED camera with serial {}; present: {}", serial, describe());
    }
    if (found->video_node.empty())
        return make_error("ZED SN{} at usb {} has no V4L2 video node: is the uvcvideo driver loaded "
                          "(modprobe uvcvideo)?", found->serial, found->video.port_path);
    return *found;
}

}  // namespace holo::zed2
