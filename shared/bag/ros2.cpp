#include "shared/bag/ros2.hpp"

#include <cmath>
#include <limits>

#include "shared/bag/cdr.hpp"

namespace holo::bag::ros2 {

namespace {

#define HOLO_ROS_SEP "================================================================================\n"
#define HOLO_ROS_HEADER_DEPS                                                  \
    HOLO_ROS_SEP "MSG: std_msgs/Header\n"                                     \
                 "builtin_interfaces/Time stamp\n"                            \
                 "string frame_id\n" HOLO_ROS_SEP "MSG: builtin_interfaces/Time\n" \
                 "int32 sec\n"                                                \
                 "uint32 nanosec\n"

constexpr std::string_view kImageDef =
    "std_msgs/Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "string encoding\n"
    "uint8 is_bigendian\n"
    "uint32 step\n"
    "uint8[] data\n" HOLO_ROS_HEADER_DEPS;

constexpr std::string_view kCameraInfoDef =
    "std_msgs/Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "string distortion_model\n"
    "float64[] d\n"
    "float64[9] k\n"
    "float64[9] r\n"
    "float64[12] p\n"
    "uint32 binning_x\n"
    "uint32 binning_y\n"
    "sensor_msgs/RegionOfInterest roi\n" HOLO_ROS_HEADER_DEPS HOLO_ROS_SEP
    "MSG: sensor_msgs/RegionOfInterest\n"
    "uint32 x_offset\n"
    "uint32 y_offset\n"
    "uint32 height\n"
    "uint32 width\n"
    "bool do_rectify\n";

constexpr std::string_view kPointCloud2Def =
    "std_msgs/Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "sensor_msgs/PointField[] fields\n"
    "bool is_bigendian\n"
    "uint32 point_step\n"
    "uint32 row_step\n"
    "uint8[] data\n"
    "bool is_dense\n" HOLO_ROS_HEADER_DEPS HOLO_ROS_SEP
    "MSG: sensor_msgs/PointField\n"
    "uint8 INT8=1\n"
    "uint8 UINT8=2\n"
    "uint8 INT16=3\n"
    "uint8 UINT16=4\n"
    "uint8 INT32=5\n"
    "uint8 UINT32=6\n"
    "uint8 FLOAT32=7\n"
    "uint8 FLOAT64=8\n"
    "string name\n"
    "uint32 offset\n"
    "uint8 datatype\n"
    "uint32 count\n";

constexpr std::string_view kTFMessageDef =
    "geometry_msgs/TransformStamped[] transforms\n" HOLO_ROS_SEP
    "MSG: geometry_msgs/TransformStamped\n"
    "std_msgs/Header header\n"
    "string child_frame_id\n"
    "geometry_msgs/Transform transform\n" HOLO_ROS_HEADER_DEPS HOLO_ROS_SEP
    "MSG: geometry_msgs/Transform\n"
    "geometry_msgs/Vector3 translation\n"
    "geometry_msgs/Quaternion rotation\n" HOLO_ROS_SEP
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n" HOLO_ROS_SEP
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x 0\n"
    "float64 y 0\n"
    "float64 z 0\n"
    "float64 w 1\n";

void header(cdr::Writer& w, const msgs::Header& h) {
    Stamp s = to_stamp(h.stamp_ns);
    w.i32(s.sec);
    w.u32(s.nanosec);
    w.str(std::string_view(h.frame_id, strnlen(h.frame_id, sizeof(h.frame_id))));
}

void read_header(cdr::Reader& r, Stamp& s, std::string& frame_id) {
    s.sec = r.i32();
    s.nanosec = r.u32();
    frame_id = r.str();
}

}  // namespace

const MsgType kImage{"sensor_msgs/msg/Image", kImageDef};
const MsgType kCameraInfo{"sensor_msgs/msg/CameraInfo", kCameraInfoDef};
const MsgType kPointCloud2{"sensor_msgs/msg/PointCloud2", kPointCloud2Def};
const MsgType kTFMessage{"tf2_msgs/msg/TFMessage", kTFMessageDef};

Stamp to_stamp(int64_t ns) {
    int64_t sec = ns / 1000000000;
    int64_t rem = ns % 1000000000;
    if (rem < 0) {
        rem += 1000000000;
        --sec;
    }
    return Stamp{static_cast<int32_t>(sec), static_cast<uint32_t>(rem)};
}

int64_t from_stamp(Stamp s) { return int64_t{s.sec} * 1000000000 + s.nanosec; }

bool encode_image(const msgs::Header& h, const msgs::Plane& p, mcap::ByteSpan slot,
                  mcap::Bytes& out) {
    if (p.offset == 0 || !msgs::plane_fits(p, slot.size())) return false;
    cdr::Writer w(out);
    header(w, h);
    w.u32(p.height);
    w.u32(p.width);
    w.str(msgs::encoding_name(p.encoding));
    w.u8(0);
    w.u32(p.step);
    w.bytes(slot.subspan(p.offset, size_t{p.step} * p.height));
    return true;
}

void encode_camera_info(const msgs::Header& h, const msgs::CameraInfo& c, mcap::Bytes& out) {
    cdr::Writer w(out);
    header(w, h);
    w.u32(c.height);
    w.u32(c.width);
    w.str("plumb_bob");
    w.u32(5);
    for (double d : c.distortion) w.f64(d);
    const double k[9] = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
    for (double v : k) w.f64(v);
    const double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (double v : r) w.f64(v);
    const double p[12] = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
    for (double v : p) w.f64(v);
    w.u32(0);  // binning_x
    w.u32(0);  // binning_y
    for (int i = 0; i < 4; ++i) w.u32(0);  // roi: the whole image
    w.boolean(false);
}

bool encode_point_cloud(const msgs::PointCloud& pc, mcap::ByteSpan slot, mcap::Bytes& out) {
    if (pc.points_offset > slot.size() ||
        uint64_t{pc.count} * sizeof(msgs::CloudPoint) > slot.size() - pc.points_offset)
        return false;
    cdr::Writer w(out);
    header(w, pc.header);
    w.u32(1);
    w.u32(pc.count);
    struct F {
        const char* name;
        uint32_t offset;
        uint8_t type;
    };
    // rgb follows PCL's convention (a float whose bytes are b, g, r, 0), which Foxglove and RViz
    // colour by; the rest keep the point's provenance (source camera and pixel, footprint radius).
    static constexpr F kFields[] = {{"x", 0, kFloat32},      {"y", 4, kFloat32},
                                    {"z", 8, kFloat32},      {"rgb", 12, kFloat32},
                                    {"radius", 16, kFloat32}, {"u", 20, kUint16},
                                    {"v", 22, kUint16},      {"camera", 24, kUint8},
                                    {"expanded", 25, kUint8}};
    w.u32(std::size(kFields));
    for (const F& f : kFields) {
        w.str(f.name);
        w.u32(f.offset);
        w.u8(f.type);
        w.u32(1);
    }
    w.boolean(false);
    w.u32(kPointStep);
    w.u32(kPointStep * pc.count);
    uint8_t* dst = w.bytes_uninit(size_t{kPointStep} * pc.count);
    const uint8_t* src = slot.data() + pc.points_offset;
    for (uint32_t i = 0; i < pc.count; ++i, src += sizeof(msgs::CloudPoint), dst += kPointStep) {
        msgs::CloudPoint q;
        std::memcpy(&q, src, sizeof q);
        std::memset(dst, 0, kPointStep);
        std::memcpy(dst + 0, &q.x, 4);
        std::memcpy(dst + 4, &q.y, 4);
        std::memcpy(dst + 8, &q.z, 4);
        const uint8_t bgr0[4] = {q.b, q.g, q.r, 0};
        std::memcpy(dst + 12, bgr0, 4);
        std::memcpy(dst + 16, &q.radius, 4);
        std::memcpy(dst + 20, &q.u, 2);
        std::memcpy(dst + 22, &q.v, 2);
        dst[24] = q.camera;
        dst[25] = q.expanded;
    }
    w.boolean(true);
    return true;
}

bool transform_from_matrix(const double m[16], TransformStamped& t) {
    // Column-major: element (row, col) is m[col * 4 + row].
    auto r = [&](int row, int col) { return m[col * 4 + row]; };
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double dot = 0;
            for (int k = 0; k < 3; ++k) dot += r(k, i) * r(k, j);
            if (!(std::abs(dot - (i == j ? 1.0 : 0.0)) < 1e-3)) return false;  // also rejects NaN
        }
    const double det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) -
                       r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                       r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
    if (!(det > 0.5)) return false;
    for (int i = 0; i < 3; ++i) t.translation[i] = r(i, 3);
    if (!std::isfinite(t.translation[0] + t.translation[1] + t.translation[2])) return false;
    // Shepperd's method: the largest of w, x, y, z first, for a well-conditioned division.
    const double tr = r(0, 0) + r(1, 1) + r(2, 2);
    double x, y, z, w;
    if (tr > 0) {
        double s = std::sqrt(tr + 1.0) * 2;
        w = 0.25 * s, x = (r(2, 1) - r(1, 2)) / s, y = (r(0, 2) - r(2, 0)) / s, z = (r(1, 0) - r(0, 1)) / s;
    } else if (r(0, 0) > r(1, 1) && r(0, 0) > r(2, 2)) {
        double s = std::sqrt(1.0 + r(0, 0) - r(1, 1) - r(2, 2)) * 2;
        w = (r(2, 1) - r(1, 2)) / s, x = 0.25 * s, y = (r(0, 1) + r(1, 0)) / s, z = (r(0, 2) + r(2, 0)) / s;
    } else if (r(1, 1) > r(2, 2)) {
        double s = std::sqrt(1.0 + r(1, 1) - r(0, 0) - r(2, 2)) * 2;
        w = (r(0, 2) - r(2, 0)) / s, x = (r(0, 1) + r(1, 0)) / s, y = 0.25 * s, z = (r(1, 2) + r(2, 1)) / s;
    } else {
        double s = std::sqrt(1.0 + r(2, 2) - r(0, 0) - r(1, 1)) * 2;
        w = (r(1, 0) - r(0, 1)) / s, x = (r(0, 2) + r(2, 0)) / s, y = (r(1, 2) + r(2, 1)) / s, z = 0.25 * s;
    }
    const double n = std::sqrt(x * x + y * y + z * z + w * w);
    if (w < 0) x = -x, y = -y, z = -z, w = -w;  // one of the two equal quaternions, for stable output
    t.rotation[0] = x / n, t.rotation[1] = y / n, t.rotation[2] = z / n, t.rotation[3] = w / n;
    return true;
}

void encode_tf_message(std::span<const TransformStamped> transforms, mcap::Bytes& out) {
    cdr::Writer w(out);
    w.u32(static_cast<uint32_t>(transforms.size()));
    for (const TransformStamped& t : transforms) {
        w.i32(t.stamp.sec);
        w.u32(t.stamp.nanosec);
        w.str(t.frame_id);
        w.str(t.child_frame_id);
        for (double v : t.translation) w.f64(v);
        for (double v : t.rotation) w.f64(v);
    }
}

Result<std::vector<TransformStamped>> decode_tf_message(mcap::ByteSpan b) {
    cdr::Reader r(b);
    std::vector<TransformStamped> out;
    const uint32_t n = r.u32();
    for (uint32_t i = 0; i < n && r.ok(); ++i) {
        TransformStamped t;
        read_header(r, t.stamp, t.frame_id);
        t.child_frame_id = r.str();
        for (double& v : t.translation) v = r.f64();
        for (double& v : t.rotation) v = r.f64();
        out.push_back(std::move(t));
    }
    if (!r.ok()) return make_error("tf2_msgs/TFMessage: CDR data too short");
    return out;
}

void shift_stamp(mcap::Bytes& cdr, int64_t offset_ns) {
    // std_msgs/Header first: int32 sec at byte 4 (after the encapsulation), uint32 nanosec at 8.
    if (cdr.size() < 12 || offset_ns == 0) return;
    Stamp s;
    std::memcpy(&s.sec, cdr.data() + 4, 4);
    std::memcpy(&s.nanosec, cdr.data() + 8, 4);
    s = to_stamp(from_stamp(s) + offset_ns);
    std::memcpy(cdr.data() + 4, &s.sec, 4);
    std::memcpy(cdr.data() + 8, &s.nanosec, 4);
}

uint64_t unknown_depth_to_nan(mcap::Bytes& cdr) {
    auto img = decode_image(cdr);
    if (!img || img->encoding != "32FC1" || img->is_bigendian) return 0;
    if (uint64_t{img->step} * img->height > img->data.size() || uint64_t{img->width} * 4 > img->step)
        return 0;
    uint8_t* data = cdr.data() + (img->data.data() - cdr.data());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    uint64_t changed = 0;
    for (uint32_t v = 0; v < img->height; ++v) {
        uint8_t* row = data + size_t{img->step} * v;
        for (uint32_t u = 0; u < img->width; ++u) {
            float d;
            std::memcpy(&d, row + 4 * u, 4);
            if (d == 0.0f) {
                std::memcpy(row + 4 * u, &nan, 4);
                ++changed;
            }
        }
    }
    return changed;
}

Result<Image> decode_image(mcap::ByteSpan b) {
    cdr::Reader r(b);
    Image m;
    read_header(r, m.stamp, m.frame_id);
    m.height = r.u32();
    m.width = r.u32();
    m.encoding = r.str();
    m.is_bigendian = r.u8();
    m.step = r.u32();
    m.data = r.bytes();
    if (!r.ok()) return make_error("sensor_msgs/Image: CDR data too short");
    return m;
}

Result<CameraInfo> decode_camera_info(mcap::ByteSpan b) {
    cdr::Reader r(b);
    CameraInfo m;
    read_header(r, m.stamp, m.frame_id);
    m.height = r.u32();
    m.width = r.u32();
    m.distortion_model = r.str();
    uint32_t nd = r.u32();
    for (uint32_t i = 0; i < nd && r.ok(); ++i) m.d.push_back(r.f64());
    for (double& v : m.k) v = r.f64();
    for (double& v : m.r) v = r.f64();
    for (double& v : m.p) v = r.f64();
    if (!r.ok()) return make_error("sensor_msgs/CameraInfo: CDR data too short");
    return m;
}

Result<PointCloud2> decode_point_cloud2(mcap::ByteSpan b) {
    cdr::Reader r(b);
    PointCloud2 m;
    read_header(r, m.stamp, m.frame_id);
    m.height = r.u32();
    m.width = r.u32();
    uint32_t nf = r.u32();
    for (uint32_t i = 0; i < nf && r.ok(); ++i) {
        PointField f;
        f.name = r.str();
        f.offset = r.u32();
        f.datatype = r.u8();
        f.count = r.u32();
        m.fields.push_back(std::move(f));
    }
    m.is_bigendian = r.boolean();
    m.point_step = r.u32();
    m.row_step = r.u32();
    m.data = r.bytes();
    m.is_dense = r.boolean();
    if (!r.ok()) return make_error("sensor_msgs/PointCloud2: CDR data too short");
    return m;
}

}  // namespace holo::bag::ros2
