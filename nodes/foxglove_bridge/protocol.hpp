#pragma once
// The Foxglove WebSocket protocol v1 (subprotocol `foxglove.websocket.v1`,
// https://github.com/foxglove/ws-protocol/blob/main/docs/spec.md), the part this server speaks:
// serverInfo, status and advertise (JSON, server to client; channels are never withdrawn), subscribe and
// unsubscribe (JSON, client to server) and Message Data (binary opcode 0x01: uint32 subscription
// id, uint64 timestamp in ns, the payload; integers little-endian). Pure functions, unit-tested;
// the WebSocket server around them is server.hpp.

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::foxglove {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr uint8_t kOpMessageData = 0x01;
inline constexpr size_t kMessageDataHeader = 1 + 4 + 8;

/// One advertised channel.
struct Channel {
    uint32_t id = 0;
    std::string topic;            ///< "/cam0/fg/color"
    std::string encoding;         ///< "cdr"
    std::string schema_name;      ///< "sensor_msgs/msg/Image"
    std::string schema;           ///< the ros2msg text
    std::string schema_encoding;  ///< "ros2msg"
};

enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

std::string server_info(std::string_view name, std::string_view session_id);
std::string status(StatusLevel level, std::string_view message);
std::string advertise(const std::vector<const Channel*>& channels);

struct Subscription {
    uint32_t id = 0;
    uint32_t channel_id = 0;
};
struct Subscribe {
    std::vector<Subscription> subscriptions;
};
struct Unsubscribe {
    std::vector<uint32_t> subscription_ids;
};
/// An op this server does not implement (its name, for a status reply).
struct Unsupported {
    std::string op;
};
using ClientMessage = std::variant<Subscribe, Unsubscribe, Unsupported>;

/// Parses one text message from a client. Malformed JSON, a missing `op` or a field of the wrong
/// type is an error (naming what is wrong); a well-formed op this server lacks is Unsupported.
Result<ClientMessage> parse_client_message(std::string_view text);

/// The 13 bytes before the payload of a Message Data frame.
void message_data_header(uint32_t subscription_id, uint64_t timestamp_ns, uint8_t out[kMessageDataHeader]);

}  // namespace holo::foxglove
