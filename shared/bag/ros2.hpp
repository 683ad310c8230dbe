#pragma once
// The standard ROS 2 messages a bag mirrors holo messages on (schema encoding `ros2msg`, message
// encoding `cdr`), so bags open in Foxglove and ROS 2 tools: sensor_msgs/msg/Image,
// sensor_msgs/msg/CameraInfo, sensor_msgs/msg/PointCloud2 and std_msgs/msg/Header inside them.
// Encoders write from holo message structs; decoders exist for tests and `holo bag info`.

#include <string>
#include <string_view>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "shared/bag/mcap.hpp"

namespace holo::bag::ros2 {

/// A message type as MCAP's ros2msg schema wants it: the full name and the .msg text followed by
/// the definitions it depends on, each after a "====...\nMSG: pkg/Type" separator.
struct MsgType {
    std::string_view name;        ///< e.g. "sensor_msgs/msg/Image"
    std::string_view definition;
};
extern const MsgType kImage;
extern const MsgType kCameraInfo;
extern const MsgType kPointCloud2;

struct Stamp {
    int32_t sec = 0;
    uint32_t nanosec = 0;
};
/// builtin_interfaces/Time from nanoseconds (floor division, so negative stamps stay ordered).
Stamp to_stamp(int64_t ns);
int64_t from_stamp(Stamp s);

/// sensor_msgs/PointField datatypes.
enum PointFieldType : uint8_t { kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5,
                                kUint32 = 6, kFloat32 = 7, kFloat64 = 8 };

/// Point layout of the PointCloud2 a holo PointCloud becomes (bytes per point: kPointStep).
inline constexpr uint32_t kPointStep = 28;

/// Encodes one plane of a message (`slot` = the whole message) as sensor_msgs/Image. Returns
/// false when the plane is absent (offset 0) or does not fit inside the slot.
bool encode_image(const msgs::Header& h, const msgs::Plane& p, mcap::ByteSpan slot,
                  mcap::Bytes& out);
void encode_camera_info(const msgs::Header& h, const msgs::CameraInfo& c, mcap::Bytes& out);
/// Returns false when the points do not fit inside the slot.
bool encode_point_cloud(const msgs::PointCloud& pc, mcap::ByteSpan slot, mcap::Bytes& out);

struct Image {
    Stamp stamp;
    std::string frame_id;
    uint32_t height = 0, width = 0;
    std::string encoding;
    uint8_t is_bigendian = 0;
    uint32_t step = 0;
    mcap::ByteSpan data;
};
struct CameraInfo {
    Stamp stamp;
    std::string frame_id;
    uint32_t height = 0, width = 0;
    std::string distortion_model;
    std::vector<double> d;
    double k[9], r[9], p[12];
};
struct PointField {
    std::string name;
    uint32_t offset;
    uint8_t datatype;
    uint32_t count;
};
struct PointCloud2 {
    Stamp stamp;
    std::string frame_id;
    uint32_t height = 0, width = 0;
    std::vector<PointField> fields;
    bool is_bigendian = false;
    uint32_t point_step = 0, row_step = 0;
    mcap::ByteSpan data;
    bool is_dense = false;
};
Result<Image> decode_image(mcap::ByteSpan cdr);
Result<CameraInfo> decode_camera_info(mcap::ByteSpan cdr);
Result<PointCloud2> decode_point_cloud2(mcap::ByteSpan cdr);

}  // namespace holo::bag::ros2
