#pragma once
// A Foxglove WebSocket server (protocol.hpp) on websocketpp + Boost.Asio: one I/O thread owns the
// connections and their subscriptions; channels are added and messages published from any thread.
// A message is copied once per subscribed client into that client's send queue; a client whose
// queue already holds more than `max_client_buffer` bytes gets no new message until it drains
// (dropped for that client, counted), so a slow client never holds back the node or other clients.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nodes/foxglove_bridge/protocol.hpp"
#include "shared/core/result.hpp"

namespace holo::foxglove {

struct ServerOptions {
    std::string host = "127.0.0.1";
    uint16_t port = 8765;                        ///< 0: a free port chosen by the OS (port() tells)
    std::string name = "holo foxglove_bridge";
    size_t max_client_buffer = 32u << 20;        ///< bytes queued per client before its frames drop
    size_t max_queued = 64u << 20;               ///< bytes handed to the I/O thread, not yet queued
    size_t max_client_message = 1u << 20;        ///< largest text message a client may send
};

struct ServerStats {
    uint64_t clients = 0;            ///< connected now
    uint64_t connections = 0;        ///< accepted since start
    uint64_t messages_sent = 0;      ///< Message Data frames queued to clients
    uint64_t bytes_sent = 0;
    uint64_t dropped_slow = 0;       ///< frames not sent to a client whose queue was full
    uint64_t dropped_busy = 0;       ///< frames dropped before the I/O thread (it fell behind)
    uint64_t bad_client_messages = 0;
};

inline constexpr uint32_t kMaxChannels = 1024;

class Server {
public:
    /// Binds and listens; a bind error (address in use, not an address) is an error.
    static Result<std::unique_ptr<Server>> start(const ServerOptions& options);
    ~Server();  ///< closes every connection and joins the I/O thread
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    uint16_t port() const { return port_; }
    /// Adds a channel (its id is assigned here) and advertises it to every connected client.
    /// Thread-safe. Returns the id; 0 when kMaxChannels are taken.
    uint32_t add_channel(Channel c);
    /// Whether any client subscribes to the channel now (cheap; for skipping encode work).
    bool subscribed(uint32_t channel_id) const {
        return channel_id < kMaxChannels && subscribers_[channel_id].load(std::memory_order_relaxed) > 0;
    }
    /// Sends the payload to every client subscribed to the channel. Thread-safe; never blocks.
    void publish(uint32_t channel_id, uint64_t timestamp_ns, std::shared_ptr<const std::vector<uint8_t>> payload);
    ServerStats stats() const;
    /// Frames dropped (slow clients and busy I/O thread) since the last call.
    uint64_t take_dropped();

    struct Impl;

private:
    explicit Server(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
    uint16_t port_ = 0;
    std::array<std::atomic<uint32_t>, kMaxChannels> subscribers_{};
    friend struct Impl;
};

}  // namespace holo::foxglove
