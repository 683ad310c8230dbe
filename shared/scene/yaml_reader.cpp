#include "shared/scene/yaml_reader.hpp"

#include <cmath>

#include <fmt/format.h>

namespace holo::scene::detail {

void ErrorSink::add(const YAML::Mark& mark, const std::string& what) {
    if (first) return;
    if (mark.is_null())
        first = fmt::format("{}: {}", source, what);
    else
        first = fmt::format("{}:{}:{}: {}", source, mark.line + 1, mark.column + 1, what);
}

MapReader::MapReader(const YAML::Node& node, std::string path, ErrorSink& sink)
    : node_(node), path_(std::move(path)), sink_(sink) {
    if (!node_.IsMap())
        sink_.add(node_.Mark(), fmt::format("{}: expected a mapping", path_.empty() ? "file" : path_));
}

std::string MapReader::key_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
}

bool MapReader::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YAML::Node MapReader::node(const std::string& key) const {
    const_cast<MapReader*>(this)->read_.insert(key);
    if (!node_.IsMap()) return YAML::Node();
    return node_[key];
}

double MapReader::scalar_number(const YAML::Node& n, const std::string& key, double lo, double hi) {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
        sink_.add(n.Mark(), fmt::format("{}: expected a number in [{}, {}], found '{}'", key_path(key),
                                        lo, hi, n.IsScalar() ? n.Scalar() : std::string("<not a scalar>")));
        return lo;
    }
    if (v < lo || v > hi) {
        sink_.add(n.Mark(), fmt::format("{}: {} is out of range [{}, {}]", key_path(key), n.Scalar(), lo, hi));
        return lo;
    }
    return v;
}

double MapReader::number(const std::string& key, double def, double lo, double hi) {
    YAML::Node n = node(key);
    if (!n) return def;
    return scalar_number(n, key, lo, hi);
}

double MapReader::number_required(const std::string& key, double lo, double hi) {
    YAML::Node n = node(key);
    if (!n) {
        sink_.add(node_.Mark(), fmt::format("{}: required key missing (a number in [{}, {}])",
                                            key_path(key), lo, hi));
        return lo;
    }
    return scalar_number(n, key, lo, hi);
}

int MapReader::integer(const std::string& key, int def, int lo, int hi) {
    YAML::Node n = node(key);
    if (!n) return def;
    int v = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
        sink_.add(n.Mark(), fmt::format("{}: expected an integer in [{}, {}], found '{}'", key_path(key),
                                        lo, hi, n.IsScalar() ? n.Scalar() : std::string("<not a scalar>")));
        return lo;
    }
    if (v < lo || v > hi) {
        sink_.add(n.Mark(), fmt::format("{}: {} is out of range [{}, {}]", key_path(key), v, lo, hi));
        return lo;
    }
    return v;
}

bool MapReader::boolean(const std::string& key, bool def) {
    YAML::Node n = node(key);
    if (!n) return def;
    bool v = def;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
        sink_.add(n.Mark(), fmt::format("{}: expected true or false, found '{}'", key_path(key),
                                        n.IsScalar() ? n.Scalar() : std::string("<not a scalar>")));
    }
    return v;
}

std::string MapReader::string(const std::string& key, const std::string& def) {
    YAML::Node n = node(key);
    if (!n) return def;
    if (!n.IsScalar()) {
        sink_.add(n.Mark(), fmt::format("{}: expected a string", key_path(key)));
        return def;
    }
    return n.Scalar();
}

std::string MapReader::string_required(const std::string& key) {
    YAML::Node n = node(key);
    if (!n || !n.IsScalar()) {
        sink_.add(n ? n.Mark() : node_.Mark(), fmt::format("{}: required string missing", key_path(key)));
        return {};
    }
    return n.Scalar();
}

std::string MapReader::choice(const std::string& key, const std::string& def,
                              const std::vector<std::string>& allowed) {
    YAML::Node n = node(key);
    std::string v = def;
    if (n) {
        if (!n.IsScalar()) {
            v.clear();
        } else {
            v = n.Scalar();
        }
    }
    for (const auto& a : allowed)
        if (a == v) return v;
    sink_.add(n ? n.Mark() : node_.Mark(),
              fmt::format("{}: '{}' is not allowed (allowed: {})", key_path(key), v, fmt::join(allowed, ", ")));
    return allowed.empty() ? def : allowed.front();
}

bool read_numbers(const YAML::Node& n, int count, float* out, const std::string& key, ErrorSink& sink) {
    if (!n.IsSequence() || static_cast<int>(n.size()) != count) {
        sink.add(n.Mark(), fmt::format("{}: expected a list of {} numbers", key, count));
        return false;
    }
    for (int i = 0; i < count; ++i) {
        double v = 0.0;
        if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v)) {
            sink.add(n[i].Mark(), fmt::format("{}[{}]: expected a number, found '{}'", key, i,
                                              n[i].IsScalar() ? n[i].Scalar() : std::string("<not a scalar>")));
            return false;
        }
        out[i] = static_cast<float>(v);
    }
    return true;
}

glm::vec3 MapReader::vec3(const std::string& key, const glm::vec3& def) {
    YAML::Node n = node(key);
    if (!n) return def;
    glm::vec3 v = def;
    read_numbers(n, 3, &v.x, key_path(key), sink_);
    return v;
}

glm::vec2 MapReader::vec2(const std::string& key, const glm::vec2& def) {
    YAML::Node n = node(key);
    if (!n) return def;
    glm::vec2 v = def;
    read_numbers(n, 2, &v.x, key_path(key), sink_);
    return v;
}

void MapReader::finish() {
    if (!node_.IsMap()) return;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
        std::string k = it->first.Scalar();
        if (!read_.count(k)) {
            std::vector<std::string> known(read_.begin(), read_.end());
            sink_.add(it->first.Mark(), fmt::format("{}: unknown key (known here: {})", key_path(k),
                                                    fmt::join(known, ", ")));
        }
    }
}

}  // namespace holo::scene::detail
