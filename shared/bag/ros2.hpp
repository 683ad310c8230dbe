#pragma once
// The standard ROS 2 messages a bag mirrors holo messages on (schema encoding `ros2msg`, message
// encoding `cdr`), so bags open in Foxglove and ROS 2 tools: sensor_msgs/msg/Image,
// sensor_msgs/msg/CameraInfo, sensor_msgs/msg/PointCloud2, tf2_msgs/msg/TFMessage and
// std_msgs/msg/Header inside them.
// Encoders write from holo message structs; decoders exist for tests and `holo bag info`.

#include <span>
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
extern const MsgType kTFMessage;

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

/// geometry_msgs/TransformStamped: the pose of `child_frame_id` in `frame_id` (x_parent =
/// R(rotation) * x_child + translation), rotation as a unit quaternion x, y, z, w.
struct TransformStamped {
    Stamp stamp;
    std::string frame_id;
    std::string child_frame_id;
    double translation[3] = {0, 0, 0};
    double rotation[4] = {0, 0, 0, 1};
};
/// The transform of a 4x4 column-major rigid matrix (msgs::CameraInfo::world_from_camera).
/// Returns false when its upper 3x3 is not a rotation (orthonormal, det +1, within 1e-3), e.g. the
/// all-zero matrix of a frame that carries no pose.
bool transform_from_matrix(const double m[16], TransformStamped& t);
void encode_tf_message(std::span<const TransformStamped> transforms, mcap::Bytes& out);
Result<std::vector<TransformStamped>> decode_tf_message(mcap::ByteSpan cdr);

/// Adds `offset_ns` to the header stamp of a CDR message that begins with a std_msgs/Header
/// (every message above does): a monotonic stamp becomes a wall-clock one.
void shift_stamp(mcap::Bytes& cdr, int64_t offset_ns);
/// In a CDR sensor_msgs/Image of encoding 32FC1, writes NaN over every 0.0 (REP 118: NaN is "no
/// measurement"; holo depth planes write unknown as 0, and too close as -inf, which REP 118
/// keeps). Returns the pixels changed; other encodings are left alone (0).
uint64_t unknown_depth_to_nan(mcap::Bytes& cdr);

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
