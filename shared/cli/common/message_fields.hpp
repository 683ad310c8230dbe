#pragma once
// A message's fields as YAML, for `holo topic echo` (as `ros2 topic echo` prints a message):
// every fixed field by name, the variable-size arrays elided to their shape and size
// ("data: <640x360 rgb8, 691200 bytes>"). Knows every type in msgs/; other types print only
// their header. Pure: no ring, no I/O.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace holo::cli {

/// The YAML of one message of type `type_name` (e.g. "holo/Blob") whose bytes are `data`, one
/// field per line, nested maps indented by two spaces. A message shorter than its fixed struct
/// gives one line saying so; planes that lie outside the message are marked "outside the
/// message".
std::string message_fields(std::string_view type_name, std::span<const std::byte> data);

}  // namespace holo::cli
