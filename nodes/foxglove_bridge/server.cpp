#include "nodes/foxglove_bridge/server.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <variant>

#include "shared/log/log.hpp"

namespace holo::foxglove {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

struct Server::Impl {
    Server* owner = nullptr;
    ServerOptions opt;
    WsServer ws;
    std::thread io;
    std::string session_id;

    // Channels: added from any thread, read by the I/O thread.
    mutable std::mutex channels_mu;
    std::map<uint32_t, Channel> channels;
    uint32_t next_channel = 1;

    // I/O thread only.
    struct Client {
        std::map<uint32_t, uint32_t> sub_to_channel;
        std::map<uint32_t, uint32_t> channel_to_sub;
    };
    std::map<Hdl, Client, std::owner_less<Hdl>> clients;

    std::atomic<uint64_t> queued{0};
    std::atomic<uint64_t> n_clients{0}, connections{0}, sent{0}, bytes{0}, dropped_slow{0}, dropped_busy{0},
        bad_messages{0}, dropped_reported{0};
    log::Throttle slow_log{std::chrono::seconds(5)};
    log::Throttle busy_log{std::chrono::seconds(5)};
    log::Throttle bad_log{std::chrono::seconds(5)};
    log::Throttle refused_log{std::chrono::seconds(5)};

    void send_text(Hdl h, const std::string& text) {
        websocketpp::lib::error_code ec;
        ws.send(h, text, websocketpp::frame::opcode::text, ec);
    }

    void on_open(Hdl h) {
        clients.emplace(h, Client{});
        n_clients = clients.size();
        ++connections;
        std::string remote;
        websocketpp::lib::error_code ec;
        if (auto con = ws.get_con_from_hdl(h, ec)) remote = con->get_remote_endpoint();
        log::info("Foxglove client connected: {} ({} connected)", remote, clients.size());
        send_text(h, server_info(opt.name, session_id));
        std::vector<const Channel*> list;
        std::lock_guard<std::mutex> lk(channels_mu);
        for (const auto& [id, c] : channels) list.push_back(&c);
        send_text(h, advertise(list));  // always one, even with no channel yet (the spec asks for it)
    }

    void on_close(Hdl h) {
        auto it = clients.find(h);
        if (it == clients.end()) return;
        for (const auto& [ch, sub] : it->second.channel_to_sub) owner->subscribers_[ch].fetch_sub(1);
        clients.erase(it);
        n_clients = clients.size();
        log::info("Foxglove client disconnected ({} connected)", clients.size());
    }

    void bad(Hdl h, const std::string& why) {
        ++bad_messages;
        log::warn_throttled(bad_log, "Foxglove client message ignored: {}", why);
        send_text(h, status(StatusLevel::kError, why));
    }

    void on_message(Hdl h, WsServer::message_ptr msg) {
        auto it = clients.find(h);
        if (it == clients.end()) return;
        Client& c = it->second;
        if (msg->get_opcode() != websocketpp::frame::opcode::text)
            return bad(h, "binary client messages are not supported (no clientPublish capability)");
        auto m = parse_client_message(msg->get_payload());
        if (!m) return bad(h, m.error().message);
        if (auto* s = std::get_if<Subscribe>(&*m)) {
            for (const Subscription& sub : s->subscriptions) {
                bool known;
                {
                    std::lock_guard<std::mutex> lk(channels_mu);
                    known = channels.count(sub.channel_id) > 0;
                }
                if (!known) {
                    bad(h, fmt::format("subscribe: no channel {}", sub.channel_id));
                    continue;
                }
                if (c.sub_to_channel.count(sub.id)) {
                    bad(h, fmt::format("subscribe: subscription id {} is in use", sub.id));
                    continue;
                }
                if (c.channel_to_sub.count(sub.channel_id)) {
                    bad(h, fmt::format("subscribe: channel {} is subscribed already", sub.channel_id));
                    continue;
                }
                c.sub_to_channel[sub.id] = sub.channel_id;
                c.channel_to_sub[sub.channel_id] = sub.id;
                owner->subscribers_[sub.channel_id].fetch_add(1);
            }
        } else if (auto* u = std::get_if<Unsubscribe>(&*m)) {
            for (uint32_t id : u->subscription_ids) {
                auto s = c.sub_to_channel.find(id);
                if (s == c.sub_to_channel.end()) {
                    bad(h, fmt::format("unsubscribe: no subscription {}", id));
                    continue;
                }
                owner->subscribers_[s->second].fetch_sub(1);
                c.channel_to_sub.erase(s->second);
                c.sub_to_channel.erase(s);
            }
        } else {
            bad(h, fmt::format("op '{}' is not supported by this server", std::get<Unsupported>(*m).op));
        }
    }

    /// I/O thread: queue one message to every subscribed client that is not behind.
    void deliver(uint32_t channel, uint64_t ts, const std::vector<uint8_t>& payload) {
        for (auto& [h, c] : clients) {
            auto s = c.channel_to_sub.find(channel);
            if (s == c.channel_to_sub.end()) continue;
            websocketpp::lib::error_code ec;
            auto con = ws.get_con_from_hdl(h, ec);
            if (!con || con->get_state() != websocketpp::session::state::open) continue;
            const size_t queued_there = con->get_buffered_amount();
            if (queued_there > 0 && queued_there + payload.size() > opt.max_client_buffer) {
                ++dropped_slow;
                log::warn_throttled(slow_log, "Foxglove client {} is behind ({} bytes queued); frames dropped for it",
                                    con->get_remote_endpoint(), queued_there);
                continue;
            }
            auto msg = con->get_message(websocketpp::frame::opcode::binary, kMessageDataHeader + payload.size());
            uint8_t head[kMessageDataHeader];
            message_data_header(s->second, ts, head);
            msg->append_payload(head, sizeof head);
            msg->append_payload(payload.data(), payload.size());
            if (con->send(msg)) continue;  // an error code: the connection is closing
            ++sent;
            bytes += kMessageDataHeader + payload.size();
        }
    }
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<Server>> Server::start(const ServerOptions& options) {
    auto impl = std::make_unique<Impl>();
    std::unique_ptr<Server> server(new Server(std::move(impl)));
    Impl& d = *server->impl_;
    d.owner = server.get();
    d.opt = options;
    d.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
    boost::system::error_code bec;
    const auto address = boost::asio::ip::make_address(options.host, bec);
    if (bec) return make_error("host '{}' is not an IP address: {}", options.host, bec.message());
    try {
        d.ws.clear_access_channels(websocketpp::log::alevel::all);
        d.ws.clear_error_channels(websocketpp::log::elevel::all);
        d.ws.set_error_channels(websocketpp::log::elevel::fatal);
        d.ws.init_asio();
        d.ws.set_reuse_addr(true);
        d.ws.set_max_message_size(options.max_client_message);
        d.ws.set_tcp_pre_init_handler([&d](Hdl h) {
            websocketpp::lib::error_code ec;
            if (auto con = d.ws.get_con_from_hdl(h, ec)) {
                boost::system::error_code e;
                con->get_socket().set_option(boost::asio::ip::tcp::no_delay(true), e);
            }
        });
        d.ws.set_validate_handler([&d](Hdl h) {
            websocketpp::lib::error_code ec;
            auto con = d.ws.get_con_from_hdl(h, ec);
            if (!con) return false;
            for (const std::string& p : con->get_requested_subprotocols())
                if (p == kSubprotocol) {
                    con->select_subprotocol(p, ec);
                    return !ec;
                }
            log::warn_throttled(d.refused_log, "WebSocket client {} refused: it does not offer subprotocol {}",
                                con->get_remote_endpoint(), kSubprotocol);
            return false;
        });
        d.ws.set_open_handler([&d](Hdl h) { d.on_open(h); });
        d.ws.set_close_handler([&d](Hdl h) { d.on_close(h); });
        d.ws.set_fail_handler([&d](Hdl h) { d.on_close(h); });
        d.ws.set_message_handler([&d](Hdl h, WsServer::message_ptr m) { d.on_message(h, std::move(m)); });
        websocketpp::lib::error_code ec;
        d.ws.listen(boost::asio::ip::tcp::endpoint(address, options.port), ec);
        if (ec) return make_error("cannot listen on {}:{}: {}", options.host, options.port, ec.message());
        d.ws.start_accept(ec);
        if (ec) return make_error("cannot accept on {}:{}: {}", options.host, options.port, ec.message());
        boost::system::error_code pec;
        auto ep = d.ws.get_local_endpoint(pec);
        if (pec) return make_error("cannot read the bound port: {}", pec.message());
        server->port_ = ep.port();
    } catch (const std::exception& e) {
        return make_error("WebSocket server on {}:{}: {}", options.host, options.port, e.what());
    }
    d.io = std::thread([&d] {
        for (;;) {
            try {
                d.ws.run();
                return;
            } catch (const std::exception& e) {  // a handler threw: log it and go on serving
                log::error("Foxglove server I/O thread: {}", e.what());
            }
        }
    });
    return server;
}

Server::~Server() {
    Impl& d = *impl_;
    if (!d.io.joinable()) return;  // start() failed before the I/O thread: nothing runs
    boost::asio::post(d.ws.get_io_service(), [&d] {
        websocketpp::lib::error_code ec;
        d.ws.stop_listening(ec);
        for (auto& [h, c] : d.clients) d.ws.close(h, websocketpp::close::status::going_away, "server stops", ec);
    });
    // Give the clients a moment for the closing handshake, then stop whatever is left.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (d.n_clients.load() > 0 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    d.ws.stop();
    if (d.io.joinable()) d.io.join();
}

uint32_t Server::add_channel(Channel c) {
    Impl& d = *impl_;
    uint32_t id;
    {
        std::lock_guard<std::mutex> lk(d.channels_mu);
        if (d.next_channel >= kMaxChannels) return 0;
        id = d.next_channel++;
        c.id = id;
        d.channels.emplace(id, std::move(c));
    }
    boost::asio::post(d.ws.get_io_service(), [&d, id] {
        std::string text;
        {
            std::lock_guard<std::mutex> lk(d.channels_mu);
            text = advertise({&d.channels.at(id)});
        }
        for (auto& [h, c] : d.clients) d.send_text(h, text);
    });
    return id;
}

void Server::publish(uint32_t channel_id, uint64_t timestamp_ns, std::shared_ptr<const std::vector<uint8_t>> payload) {
    Impl& d = *impl_;
    if (!subscribed(channel_id) || !payload) return;
    const uint64_t n = payload->size();
    if (d.queued.load(std::memory_order_relaxed) + n > d.opt.max_queued) {
        ++d.dropped_busy;
        log::warn_throttled(d.busy_log, "Foxglove server I/O thread is behind ({} bytes waiting); frames dropped",
                            d.queued.load());
        return;
    }
    d.queued += n;
    boost::asio::post(d.ws.get_io_service(), [&d, channel_id, timestamp_ns, payload = std::move(payload), n] {
        d.queued -= n;
        d.deliver(channel_id, timestamp_ns, *payload);
    });
}

ServerStats Server::stats() const {
    const Impl& d = *impl_;
    ServerStats s;
    s.clients = d.n_clients;
    s.connections = d.connections;
    s.messages_sent = d.sent;
    s.bytes_sent = d.bytes;
    s.dropped_slow = d.dropped_slow;
    s.dropped_busy = d.dropped_busy;
    s.bad_client_messages = d.bad_messages;
    return s;
}

uint64_t Server::take_dropped() {
    Impl& d = *impl_;
    const uint64_t now = d.dropped_slow.load() + d.dropped_busy.load();
    return now - d.dropped_reported.exchange(now);
}

}  // namespace holo::foxglove
