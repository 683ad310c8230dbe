#include "nodes/foxglove_bridge/protocol.hpp"

#include <json/json.h>

#include <cstring>
#include <exception>
#include <limits>
#include <memory>

namespace holo::foxglove {

namespace {

std::string write(const Json::Value& v) {
    Json::StreamWriterBuilder b;
    b["indentation"] = "";
    b["emitUTF8"] = true;
    return Json::writeString(b, v);
}

/// A JSON number that is a uint32 (ids): integral, 0 .. 2^32-1.
bool as_u32(const Json::Value& v, uint32_t& out) {
    if (!v.isNumeric()) return false;
    if (v.isUInt()) {
        out = v.asUInt();
        return true;
    }
    if (v.isDouble()) {
        const double d = v.asDouble();
        if (d >= 0 && d <= std::numeric_limits<uint32_t>::max() && d == static_cast<double>(static_cast<uint32_t>(d))) {
            out = static_cast<uint32_t>(d);
            return true;
        }
    }
    return false;
}

}  // namespace

std::string server_info(std::string_view name, std::string_view session_id) {
    Json::Value v(Json::objectValue);
    v["op"] = "serverInfo";
    v["name"] = std::string(name);
    v["capabilities"] = Json::Value(Json::arrayValue);
    v["supportedEncodings"] = Json::Value(Json::arrayValue);
    v["metadata"] = Json::Value(Json::objectValue);
    v["sessionId"] = std::string(session_id);
    return write(v);
}

std::string status(StatusLevel level, std::string_view message) {
    Json::Value v(Json::objectValue);
    v["op"] = "status";
    v["level"] = static_cast<int>(level);
    v["message"] = std::string(message);
    return write(v);
}

std::string advertise(const std::vector<const Channel*>& channels) {
    Json::Value v(Json::objectValue);
    v["op"] = "advertise";
    Json::Value list(Json::arrayValue);
    for (const Channel* c : channels) {
        Json::Value e(Json::objectValue);
        e["id"] = c->id;
        e["topic"] = c->topic;
        e["encoding"] = c->encoding;
        e["schemaName"] = c->schema_name;
        e["schema"] = c->schema;
        e["schemaEncoding"] = c->schema_encoding;
        list.append(std::move(e));
    }
    v["channels"] = std::move(list);
    return write(v);
}

Result<ClientMessage> parse_client_message(std::string_view text) {
    Json::CharReaderBuilder b;
    b["collectComments"] = false;
    b["strictRoot"] = true;
    b["stackLimit"] = 64;
    std::unique_ptr<Json::CharReader> reader(b.newCharReader());
    Json::Value v;
    std::string errors;
    try {  // jsoncpp throws past its stackLimit (deep nesting) instead of reporting an error
        if (!reader->parse(text.data(), text.data() + text.size(), &v, &errors))
            return make_error("not JSON: {}", errors.substr(0, errors.find('\n')));
    } catch (const std::exception& e) {
        return make_error("not JSON: {}", e.what());
    }
    if (!v.isObject() || !v["op"].isString()) return make_error("not a JSON object with a string 'op'");
    const std::string op = v["op"].asString();
    if (op == "subscribe") {
        const Json::Value& subs = v["subscriptions"];
        if (!subs.isArray()) return make_error("subscribe: 'subscriptions' is not an array");
        Subscribe s;
        for (Json::ArrayIndex i = 0; i < subs.size(); ++i) {
            Subscription sub;
            if (!subs[i].isObject() || !as_u32(subs[i]["id"], sub.id) || !as_u32(subs[i]["channelId"], sub.channel_id))
                return make_error("subscribe: subscriptions[{}] needs uint32 'id' and 'channelId'", i);
            s.subscriptions.push_back(sub);
        }
        return ClientMessage{std::move(s)};
    }
    if (op == "unsubscribe") {
        const Json::Value& ids = v["subscriptionIds"];
        if (!ids.isArray()) return make_error("unsubscribe: 'subscriptionIds' is not an array");
        Unsubscribe u;
        for (Json::ArrayIndex i = 0; i < ids.size(); ++i) {
            uint32_t id = 0;
            if (!as_u32(ids[i], id)) return make_error("unsubscribe: subscriptionIds[{}] is not a uint32", i);
            u.subscription_ids.push_back(id);
        }
        return ClientMessage{std::move(u)};
    }
    return ClientMessage{Unsupported{op}};
}

void message_data_header(uint32_t subscription_id, uint64_t timestamp_ns, uint8_t out[kMessageDataHeader]) {
    out[0] = kOpMessageData;
    for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<uint8_t>(subscription_id >> (8 * i));
    for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<uint8_t>(timestamp_ns >> (8 * i));
}

}  // namespace holo::foxglove
