#pragma once
// Strict typed reading of a YAML mapping for exhibit files: every key read is remembered, and
// finish() reports keys nothing read. Errors carry "file:line:col" from yaml-cpp's marks.
// Internal to shared/scene (nodes read their parameters through shared/params).

#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <yaml-cpp/yaml.h>

namespace holo::scene::detail {

/// Collects the first error; readers keep going so one message names the earliest problem.
struct ErrorSink {
    std::string source;
    std::optional<std::string> first;
    void add(const YAML::Mark& mark, const std::string& what);
    bool failed() const { return first.has_value(); }
};

/// A YAML mapping read key by key. `path` is the dotted key path of the map, for messages.
class MapReader {
public:
    MapReader(const YAML::Node& node, std::string path, ErrorSink& sink);

    bool has(const std::string& key) const;
    YAML::Node node(const std::string& key) const;      ///< marks the key read
    std::string key_path(const std::string& key) const;

    double number(const std::string& key, double def, double lo, double hi);
    double number_required(const std::string& key, double lo, double hi);
    int integer(const std::string& key, int def, int lo, int hi);
    bool boolean(const std::string& key, bool def);
    std::string string(const std::string& key, const std::string& def);
    std::string string_required(const std::string& key);
    /// One of `allowed`; the error lists them.
    std::string choice(const std::string& key, const std::string& def,
                       const std::vector<std::string>& allowed);
    glm::vec3 vec3(const std::string& key, const glm::vec3& def);
    glm::vec2 vec2(const std::string& key, const glm::vec2& def);
    /// Reports keys present in the map that were never read.
    void finish();

    ErrorSink& sink() { return sink_; }
    const YAML::Node& yaml() const { return node_; }

private:
    double scalar_number(const YAML::Node& n, const std::string& key, double lo, double hi);
    YAML::Node node_;
    std::string path_;
    ErrorSink& sink_;
    std::set<std::string> read_;
};

/// Parses a [x, y, z]-style sequence of exactly `n` numbers into out; false (and an error) otherwise.
bool read_numbers(const YAML::Node& n, int count, float* out, const std::string& key, ErrorSink& sink);

}  // namespace holo::scene::detail
