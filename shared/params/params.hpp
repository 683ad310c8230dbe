#pragma once
// Node parameters: a tree of values read from a YAML params file, the launch file's inline
// `params:` map and `key:=value` overrides, each value remembering where it came from
// (file:line:col). A node reads it through typed getters with defaults and ranges; the tree
// remembers what was read, so a key nothing read (a typo, a stale setting) and a value out of
// range are errors naming the file, line, key, what was expected and what was found.
//
//   struct Config {
//       double rate_hz = 30.0;
//       std::string mode = "fast";
//       static holo::Result<Config> parse(holo::Params& p) {
//           Config c;
//           c.rate_hz = p.get("rate_hz", c.rate_hz, holo::Range<double>{0.1, 1000.0});
//           c.mode = p.get_choice("mode", c.mode, {"fast", "exact"});
//           holo::Params filter = p.sub("filter");          // nested map (may be absent)
//           c.sigma = filter.get("sigma", c.sigma, holo::Range<double>{0.0, 10.0});
//           return p.result(c);   // every error so far, plus keys nothing read
//       }
//   };
//
// Precedence (later wins): params file < inline launch params < overrides.
// A getter never fails: on a missing key it returns the default, on a bad one it records an
// error and returns the default; result()/finish() turn the recorded errors into one Error.
// Thread-safety: a Params and the sub-Params made from it share state; use from one thread.

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"

namespace holo {

/// Where a value came from. line and col are 1-based; 0 when unknown (e.g. a default).
struct Location {
    std::string file;  ///< a path, or a description such as "command line"
    int line = 0;
    int col = 0;
    /// "file:line:col", "file:line" or "file".
    std::string str() const;
};

/// Inclusive bounds for a numeric parameter.
template <typename T>
struct Range {
    T min;
    T max;
};

namespace params_detail {
struct Tree;
struct Node;
}  // namespace params_detail

/// A map of parameters (the root, or a nested map reached through sub()).
class Params {
public:
    /// An empty root map; every get() returns its default.
    Params();
    ~Params();
    Params(const Params&);
    Params& operator=(const Params&);
    Params(Params&&) noexcept;
    Params& operator=(Params&&) noexcept;

    /// Parses a YAML file whose top level is a map (an empty file is an empty map).
    /// `display_name` is the name errors use (default: `path`).
    static Result<Params> from_file(const std::string& path, const std::string& display_name = "");
    /// Parses YAML text; `source` names it in errors.
    static Result<Params> from_string(std::string_view yaml, const std::string& source);

    /// Overlays every key of `other` onto this tree (maps merge recursively; scalars and lists
    /// replace), keeping the locations of `other`'s values.
    void merge(const Params& other);
    /// Applies one `key:=value` (dotted key for nested maps: `filter.sigma:=2`); the value is parsed
    /// as YAML (`[1, 2]` is a list). The error names `origin` and the malformed text.
    Result<void> set(std::string_view assignment, const Location& origin);

    /// Typed getters. T: bool, std::string, float, double and the integer types of 16 to 64 bits
    /// (int16_t ... uint64_t; not the char types).
    /// A missing key yields `def`; a value of the wrong type or out of range records an error
    /// (naming location, key, the expected type or range and the text found) and yields `def`.
    template <typename T>
    T get(std::string_view key, T def);
    template <typename T>
    T get(std::string_view key, T def, Range<T> range);
    std::string get(std::string_view key, const char* def) { return get<std::string>(key, def); }
    /// A string that must be one of `allowed`.
    std::string get_choice(std::string_view key, std::string def,
                           std::initializer_list<std::string_view> allowed);
    /// A list of T (a YAML sequence), optionally with a required length and a per-item range.
    template <typename T>
    std::vector<T> get_list(std::string_view key, std::vector<T> def,
                            std::optional<size_t> required_size = std::nullopt);
    template <typename T>
    std::vector<T> get_list(std::string_view key, std::vector<T> def,
                            std::optional<size_t> required_size, Range<T> range);
    /// A byte count: an integer or a string with a unit (B, KiB, MiB, GiB, KB, MB, GB), e.g. "2MiB".
    uint64_t get_bytes(std::string_view key, uint64_t def, Range<uint64_t> range = {0, UINT64_MAX});

    /// The nested map at `key`; an empty map when absent (its getters return defaults). A value
    /// that is not a map records an error. Errors and the read-marks go to the same root.
    Params sub(std::string_view key);
    /// The items of a list of maps at `key` (empty when absent); each item is a Params.
    std::vector<Params> sub_list(std::string_view key);

    /// True when `key` is present in this map (does not count as reading it).
    bool has(std::string_view key) const;
    enum class Kind { kMissing, kNull, kScalar, kList, kMap };
    /// What `key` holds (does not count as reading it).
    Kind kind(std::string_view key) const;
    /// The value at `key` as one line of flow YAML with every scalar double-quoted
    /// ("5" -> "\"5\"", [1, a] -> "[\"1\", \"a\"]"), marking it read; `map_scalar` is applied
    /// to every scalar's text first (the launcher substitutes $(var ...) there). For passing a
    /// value on to another process, which parses it back with set().
    std::string flow(std::string_view key, const std::function<std::string(const std::string&)>& map_scalar = {});
    /// Keys of this map, in file order.
    std::vector<std::string> keys() const;
    /// Where `key` (or, with an empty key, this map) came from.
    Location location(std::string_view key = {}) const;

    /// Replaces the text of every scalar in this map (recursively) by f(text, its location), e.g.
    /// to substitute $(var ...) before the values are read.
    void map_scalars(const std::function<std::string(const std::string&, const Location&)>& f);

    /// Marks `key` (and everything under it) read without converting it, for keys a node
    /// deliberately ignores.
    void ignore(std::string_view key);
    /// Records an error of the caller's own about `key` ("{location}: {key}: {message}"), for
    /// checks across several values (e.g. min < max).
    void add_error(std::string_view key, std::string_view message);

    /// The recorded errors plus one per key in the whole tree that nothing read, all in one Error
    /// (one line each, in file order). Ok when there are none. Call on the root.
    Result<void> finish() const;
    /// finish(), then `value` when it is ok.
    template <typename C>
    Result<C> result(C value) const {
        if (auto r = finish(); !r) return r.error();
        return value;
    }
    /// Errors recorded so far (not counting unread keys).
    std::vector<std::string> errors() const;

    /// The values that were read, as "key: value  # file:line" lines (for a node's start-up log).
    std::string dump_read() const;

private:
    Params(std::shared_ptr<params_detail::Tree> tree, params_detail::Node* node, std::string path);
    std::shared_ptr<params_detail::Tree> tree_;
    params_detail::Node* node_;  ///< owned by tree_
    std::string path_;           ///< dotted path of this map from the root ("" for the root)
    std::shared_ptr<params_detail::Node> own_;  ///< a detached empty map (sub() of an absent key)
};

/// Parses a byte count with an optional unit ("2MiB", "512 KiB", "4096"); nullopt when malformed.
std::optional<uint64_t> parse_bytes(std::string_view text);

}  // namespace holo
