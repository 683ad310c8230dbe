#include "shared/params/params.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

#include <yaml-cpp/yaml.h>

namespace holo {

std::string Location::str() const {
    if (line <= 0) return file;
    if (col <= 0) return fmt::format("{}:{}", file, line);
    return fmt::format("{}:{}:{}", file, line, col);
}

namespace params_detail {

struct Node {
    enum Kind { kNull, kScalar, kSeq, kMap } kind = kNull;
    std::string scalar;
    std::vector<std::unique_ptr<Node>> items;
    std::vector<std::pair<std::string, std::unique_ptr<Node>>> map;
    Location loc;
    Location key_loc;      ///< where its key is, in a map (unknown-key errors point there)
    bool read = false;     ///< converted by a getter (the whole subtree counts as read)
    bool visited = false;  ///< entered by sub()/sub_list(); its children are checked one by one
    std::vector<std::string> queried;  ///< keys getters asked this map for (for "known keys")

    Node* find(std::string_view key) {
        for (auto& [k, v] : map)
            if (k == key) return v.get();
        return nullptr;
    }
    std::unique_ptr<Node> clone() const {
        auto n = std::make_unique<Node>();
        n->kind = kind;
        n->scalar = scalar;
        n->loc = loc;
        n->key_loc = key_loc;
        for (const auto& i : items) n->items.push_back(i->clone());
        for (const auto& [k, v] : map) n->map.emplace_back(k, v->clone());
        return n;
    }
};

struct Tree {
    std::unique_ptr<Node> root;
    std::vector<std::string> errors;
};

}  // namespace params_detail

using params_detail::Node;
using params_detail::Tree;

namespace {

/// Values a tree may hold once aliases are expanded (each alias is a copy here): a few hundred
/// bytes of `&a [*b, *b, ...]` would otherwise expand to billions ("billion laughs").
constexpr size_t kMaxNodes = 250'000;

/// Nesting a tree may have: an alias inside the anchor it names (`&n {a: [*n]}`) is a cycle that
/// would recurse without end (found by the launch fuzzer: a stack overflow).
constexpr int kMaxDepth = 200;

struct Limits {
    size_t nodes_left = kMaxNodes;
    bool too_deep = false;
    bool exceeded() const { return nodes_left == 0 || too_deep; }
};

/// Stops adding nodes once a limit is exceeded (the caller reports it).
std::unique_ptr<Node> convert(const YAML::Node& y, const std::string& file, Limits& lim, int depth = 0) {
    auto n = std::make_unique<Node>();
    if (lim.exceeded()) return n;
    if (depth > kMaxDepth) {
        lim.too_deep = true;
        return n;
    }
    --lim.nodes_left;
    const YAML::Mark m = y.Mark();
    n->loc = Location{file, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
    switch (y.Type()) {
        case YAML::NodeType::Scalar:
            n->kind = Node::kScalar;
            n->scalar = y.Scalar();
            break;
        case YAML::NodeType::Sequence:
            n->kind = Node::kSeq;
            for (const auto& item : y) {
                if (lim.exceeded()) break;
                n->items.push_back(convert(item, file, lim, depth + 1));
            }
            break;
        case YAML::NodeType::Map:
            n->kind = Node::kMap;
            for (const auto& kv : y) {
                if (lim.exceeded()) break;
                auto child = convert(kv.second, file, lim, depth + 1);
                // A null value has no useful mark of its own; point at its key.
                const YAML::Mark km = kv.first.Mark();
                if (child->kind == Node::kNull || child->loc.line == 0)
                    child->loc = Location{file, km.line + 1, km.column + 1};
                else if (child->kind != Node::kScalar)
                    child->loc = Location{file, km.line + 1, km.column + 1};
                child->key_loc = Location{file, km.line + 1, km.column + 1};
                n->map.emplace_back(kv.first.Scalar(), std::move(child));
            }
            break;
        default:
            n->kind = Node::kNull;
            break;
    }
    return n;
}

void set_location(Node& n, const Location& loc) {
    n.loc = loc;
    n.key_loc = loc;
    for (auto& i : n.items) set_location(*i, loc);
    for (auto& [k, v] : n.map) set_location(*v, loc);
}

void merge_into(Node& dst, const Node& src) {
    if (dst.kind != Node::kMap || src.kind != Node::kMap) {
        dst.kind = src.kind;
        dst.scalar = src.scalar;
        dst.items.clear();
        for (const auto& i : src.items) dst.items.push_back(i->clone());
        dst.map.clear();
        for (const auto& [k, v] : src.map) dst.map.emplace_back(k, v->clone());
        dst.loc = src.loc;
        if (!src.key_loc.file.empty()) dst.key_loc = src.key_loc;
        return;
    }
    for (const auto& [k, v] : src.map) {
        if (Node* d = dst.find(k))
            merge_into(*d, *v);
        else
            dst.map.emplace_back(k, v->clone());
    }
}

std::string join_path(const std::string& base, std::string_view key) {
    if (base.empty()) return std::string(key);
    return base + "." + std::string(key);
}

std::string_view kind_name(Node::Kind k) {
    switch (k) {
        case Node::kNull: return "nothing (null)";
        case Node::kScalar: return "a scalar";
        case Node::kSeq: return "a list";
        case Node::kMap: return "a map";
    }
    return "?";
}

std::string found_text(const Node& n) {
    if (n.kind == Node::kScalar) return fmt::format("'{}'", n.scalar);
    return std::string(kind_name(n.kind));
}

template <typename T>
std::string_view type_label() {
    if constexpr (std::is_same_v<T, bool>) return "a boolean (true/false)";
    else if constexpr (std::is_same_v<T, std::string>) return "a string";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else if constexpr (std::is_unsigned_v<T>) return "a non-negative integer";
    else return "an integer";
}

template <typename T>
std::optional<T> convert_scalar(const Node& n) {
    if constexpr (std::is_same_v<T, std::string>) {
        if (n.kind == Node::kScalar) return n.scalar;
        return std::nullopt;
    } else {
        if (n.kind != Node::kScalar) return std::nullopt;
        const std::string& s = n.scalar;
        if constexpr (std::is_same_v<T, bool>) {
            std::string l = s;
            std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
            if (l == "true" || l == "yes" || l == "on") return true;
            if (l == "false" || l == "no" || l == "off") return false;
            return std::nullopt;
        } else if constexpr (std::is_floating_point_v<T>) {
            if (s.empty()) return std::nullopt;
            char* end = nullptr;
            errno = 0;
            double v = std::strtod(s.c_str(), &end);
            if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
            return static_cast<T>(v);
        } else {
            const char* b = s.data();
            const char* e = s.data() + s.size();
            if (b != e && *b == '+') ++b;
            T v{};
            auto [p, ec] = std::from_chars(b, e, v);
            if (ec != std::errc() || p != e || b == e) return std::nullopt;
            return v;
        }
    }
}

template <typename T>
std::string show(const T& v) {
    if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
    else return fmt::format("{}", v);
}

void collect_unread(const Node& n, const std::string& path, std::vector<std::pair<Location, std::string>>& out) {
    if (n.read) return;
    if (n.kind == Node::kMap) {
        for (const auto& [k, v] : n.map) {
            const std::string p = join_path(path, k);
            if (v->read) continue;
            if (v->visited && (v->kind == Node::kMap || v->kind == Node::kSeq)) {
                collect_unread(*v, p, out);
                continue;
            }
            std::string known;
            std::vector<std::string> seen;
            for (const auto& q : n.queried) {
                if (std::find(seen.begin(), seen.end(), q) != seen.end()) continue;
                seen.push_back(q);
                known += (known.empty() ? "" : ", ") + q;
            }
            const Location& at = v->key_loc.file.empty() ? v->loc : v->key_loc;
            out.emplace_back(at, fmt::format("{}: {}: unknown key (nothing reads it){}", at.str(), p,
                                                 known.empty() ? std::string(" here")
                                                               : fmt::format("; known keys here: {}", known)));
        }
    } else if (n.kind == Node::kSeq && n.visited) {
        for (size_t i = 0; i < n.items.size(); ++i)
            collect_unread(*n.items[i], fmt::format("{}[{}]", path, i), out);
    }
}

void dump_node(const Node& n, const std::string& path, std::string& out) {
    if (n.read) {
        if (n.kind == Node::kScalar) {
            out += fmt::format("{}: {}  # {}\n", path, n.scalar, n.loc.str());
        } else if (n.kind == Node::kSeq) {
            std::string items;
            for (const auto& i : n.items) items += (items.empty() ? "" : ", ") + i->scalar;
            out += fmt::format("{}: [{}]  # {}\n", path, items, n.loc.str());
        }
        return;
    }
    if (n.kind == Node::kMap)
        for (const auto& [k, v] : n.map) dump_node(*v, join_path(path, k), out);
    if (n.kind == Node::kSeq)
        for (size_t i = 0; i < n.items.size(); ++i)
            dump_node(*n.items[i], fmt::format("{}[{}]", path, i), out);
}

}  // namespace

Params::Params() : tree_(std::make_shared<Tree>()), node_(nullptr) {
    tree_->root = std::make_unique<Node>();
    tree_->root->kind = Node::kMap;
    node_ = tree_->root.get();
}
Params::~Params() = default;
Params::Params(const Params&) = default;
Params& Params::operator=(const Params&) = default;
Params::Params(Params&&) noexcept = default;
Params& Params::operator=(Params&&) noexcept = default;
Params::Params(std::shared_ptr<Tree> tree, Node* node, std::string path)
    : tree_(std::move(tree)), node_(node), path_(std::move(path)) {}

Result<Params> Params::from_string(std::string_view yaml, const std::string& source) {
    YAML::Node y;
    try {
        y = YAML::Load(std::string(yaml));
    } catch (const YAML::Exception& e) {
        return make_error("{}:{}:{}: YAML syntax error: {}", source, e.mark.line + 1,
                          e.mark.column + 1, e.msg);
    }
    Params p;
    if (!y || y.IsNull()) {
        p.node_->loc = Location{source, 0, 0};
        return p;
    }
    if (!y.IsMap())
        return make_error("{}:{}:{}: expected a map of parameters at the top level, found {}",
                          source, y.Mark().line + 1, y.Mark().column + 1,
                          y.IsSequence() ? "a list" : "a scalar");
    Limits lim;
    p.tree_->root = convert(y, source, lim);
    if (lim.too_deep)
        return make_error("{}: values nested more than {} deep (an alias inside its own anchor?)", source, kMaxDepth);
    if (lim.nodes_left == 0)
        return make_error("{}: more than {} values (aliases expanding?); a params or launch file holds fewer",
                          source, kMaxNodes);
    p.node_ = p.tree_->root.get();
    p.node_->loc = Location{source, 0, 0};
    return p;
}

Result<Params> Params::from_file(const std::string& path, const std::string& display_name) {
    const std::string shown = display_name.empty() ? path : display_name;
    std::ifstream in(path);
    if (!in) return make_error("{}: cannot read params file", shown);
    std::stringstream ss;
    ss << in.rdbuf();
    return from_string(ss.str(), shown);
}

void Params::merge(const Params& other) { merge_into(*node_, *other.node_); }

Result<void> Params::set(std::string_view assignment, const Location& origin) {
    const size_t at = assignment.find(":=");
    if (at == std::string_view::npos || at == 0)
        return make_error("{}: expected key:=value, found '{}'", origin.str(), assignment);
    const std::string key(assignment.substr(0, at));
    const std::string value(assignment.substr(at + 2));
    std::unique_ptr<Node> v;
    if (value.empty()) {
        v = std::make_unique<Node>();
        v->kind = Node::kScalar;
    } else {
        try {
            Limits lim;
            v = convert(YAML::Load(value), origin.file, lim);
            if (lim.exceeded())
                return make_error("{}: {}: value has more than {} items or is nested more than {} deep", origin.str(),
                                  key, kMaxNodes, kMaxDepth);
        } catch (const YAML::Exception& e) {
            return make_error("{}: {}: cannot parse value '{}': {}", origin.str(), key, value, e.msg);
        }
    }
    set_location(*v, origin);
    v->key_loc = origin;
    Node* cur = node_;
    size_t start = 0;
    while (true) {
        const size_t dot = key.find('.', start);
        const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (part.empty()) return make_error("{}: malformed key '{}' in '{}'", origin.str(), key, assignment);
        if (cur->kind != Node::kMap) {
            cur->kind = Node::kMap;
            cur->scalar.clear();
            cur->items.clear();
            cur->loc = origin;
        }
        Node* next = cur->find(part);
        if (dot == std::string::npos) {
            if (next)
                merge_into(*next, *v);
            else
                cur->map.emplace_back(part, std::move(v));
            return ok();
        }
        if (!next) {
            auto n = std::make_unique<Node>();
            n->kind = Node::kMap;
            n->loc = origin;
            next = n.get();
            cur->map.emplace_back(part, std::move(n));
        }
        cur = next;
        start = dot + 1;
    }
}

template <typename T>
T Params::get(std::string_view key, T def) {
    node_->queried.emplace_back(key);
    Node* n = node_->find(key);
    if (!n) return def;
    n->read = true;
    if (auto v = convert_scalar<T>(*n)) return *v;
    add_error(key, fmt::format("expected {}, found {}", type_label<T>(), found_text(*n)));
    return def;
}

template <typename T>
T Params::get(std::string_view key, T def, Range<T> range) {
    Node* n = node_->find(key);
    T v = get<T>(key, def);
    if (n && convert_scalar<T>(*n) && (v < range.min || v > range.max)) {
        add_error(key, fmt::format("expected a value in [{}, {}], found {}", show(range.min),
                                   show(range.max), found_text(*n)));
        return def;
    }
    return v;
}

std::string Params::get_choice(std::string_view key, std::string def,
                               std::initializer_list<std::string_view> allowed) {
    Node* n = node_->find(key);
    std::string v = get<std::string>(key, def);
    if (!n || n->kind != Node::kScalar) return v;
    for (std::string_view a : allowed)
        if (a == v) return v;
    std::string list;
    for (std::string_view a : allowed) list += fmt::format("{}{}", list.empty() ? "" : ", ", a);
    add_error(key, fmt::format("expected one of {{{}}}, found '{}'", list, v));
    return def;
}

template <typename T>
std::vector<T> Params::get_list(std::string_view key, std::vector<T> def,
                                std::optional<size_t> required_size) {
    node_->queried.emplace_back(key);
    Node* n = node_->find(key);
    if (!n) return def;
    n->read = true;
    if (n->kind != Node::kSeq) {
        add_error(key, fmt::format("expected a list of {}, found {}", type_label<T>(), found_text(*n)));
        return def;
    }
    if (required_size && n->items.size() != *required_size) {
        add_error(key, fmt::format("expected a list of {} items, found {}", *required_size, n->items.size()));
        return def;
    }
    std::vector<T> out;
    for (size_t i = 0; i < n->items.size(); ++i) {
        auto v = convert_scalar<T>(*n->items[i]);
        if (!v) {
            tree_->errors.push_back(fmt::format("{}: {}[{}]: expected {}, found {}",
                                                n->items[i]->loc.str(), join_path(path_, key), i,
                                                type_label<T>(), found_text(*n->items[i])));
            return def;
        }
        out.push_back(*v);
    }
    return out;
}

template <typename T>
std::vector<T> Params::get_list(std::string_view key, std::vector<T> def,
                                std::optional<size_t> required_size, Range<T> range) {
    const size_t before = tree_->errors.size();
    std::vector<T> v = get_list<T>(key, def, required_size);
    if (tree_->errors.size() != before) return v;
    Node* n = node_->find(key);
    if (!n) return v;
    for (size_t i = 0; i < v.size(); ++i) {
        if (v[i] < range.min || v[i] > range.max) {
            tree_->errors.push_back(fmt::format("{}: {}[{}]: expected a value in [{}, {}], found {}",
                                                n->items[i]->loc.str(), join_path(path_, key), i,
                                                show(range.min), show(range.max), found_text(*n->items[i])));
            return def;
        }
    }
    return v;
}

uint64_t Params::get_bytes(std::string_view key, uint64_t def, Range<uint64_t> range) {
    node_->queried.emplace_back(key);
    Node* n = node_->find(key);
    if (!n) return def;
    n->read = true;
    std::optional<uint64_t> v;
    if (n->kind == Node::kScalar) v = parse_bytes(n->scalar);
    if (!v) {
        add_error(key, fmt::format("expected a byte count such as 4096, 512KiB or 2MiB, found {}", found_text(*n)));
        return def;
    }
    if (*v < range.min || *v > range.max) {
        add_error(key, fmt::format("expected a byte count in [{}, {}], found {}", range.min, range.max,
                                   found_text(*n)));
        return def;
    }
    return *v;
}

Params Params::sub(std::string_view key) {
    Node* n = node_->find(key);
    node_->queried.emplace_back(key);
    if (n && n->kind == Node::kMap) {
        n->visited = true;
        return Params(tree_, n, join_path(path_, key));
    }
    if (n && n->kind != Node::kNull) {
        n->read = true;
        add_error(key, fmt::format("expected a map, found {}", found_text(*n)));
    } else if (n) {
        n->read = true;  // `key:` with nothing after it is an empty map
    }
    // An empty detached map: its getters return defaults, errors still reach this root.
    auto empty = std::make_shared<Node>();
    empty->kind = Node::kMap;
    empty->loc = n ? n->loc : node_->loc;
    Params p(tree_, empty.get(), join_path(path_, key));
    p.own_ = std::move(empty);
    return p;
}

std::vector<Params> Params::sub_list(std::string_view key) {
    node_->queried.emplace_back(key);
    Node* n = node_->find(key);
    std::vector<Params> out;
    if (!n || n->kind == Node::kNull) {
        if (n) n->read = true;
        return out;
    }
    if (n->kind != Node::kSeq) {
        n->read = true;
        add_error(key, fmt::format("expected a list of maps, found {}", found_text(*n)));
        return out;
    }
    n->visited = true;
    for (size_t i = 0; i < n->items.size(); ++i) {
        Node* item = n->items[i].get();
        if (item->kind != Node::kMap) {
            item->read = true;
            tree_->errors.push_back(fmt::format("{}: {}[{}]: expected a map, found {}", item->loc.str(),
                                                join_path(path_, key), i, found_text(*item)));
            continue;
        }
        item->visited = true;
        out.push_back(Params(tree_, item, fmt::format("{}[{}]", join_path(path_, key), i)));
    }
    return out;
}

bool Params::has(std::string_view key) const { return node_->find(key) != nullptr; }

Params::Kind Params::kind(std::string_view key) const {
    Node* n = node_->find(key);
    if (!n) return Kind::kMissing;
    switch (n->kind) {
        case Node::kNull: return Kind::kNull;
        case Node::kScalar: return Kind::kScalar;
        case Node::kSeq: return Kind::kList;
        case Node::kMap: return Kind::kMap;
    }
    return Kind::kMissing;
}

namespace {
std::string quote(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') out += '\\';
        if (c == '\n') { out += "\\n"; continue; }
        // Control characters (a NUL would also end the argv string the value travels in) as
        // YAML escapes; found with the launch fuzz target's read-back check (a hand-written input).
        if (u < 0x20 || u == 0x7f) { out += fmt::format("\\x{:02x}", u); continue; }
        out += c;
    }
    return out + "\"";
}
std::string flow_node(const Node& n, const std::function<std::string(const std::string&)>& f) {
    switch (n.kind) {
        case Node::kNull: return "~";
        case Node::kScalar: return quote(f ? f(n.scalar) : n.scalar);
        case Node::kSeq: {
            std::string out = "[";
            for (size_t i = 0; i < n.items.size(); ++i) out += (i ? ", " : "") + flow_node(*n.items[i], f);
            return out + "]";
        }
        case Node::kMap: {
            std::string out = "{";
            for (size_t i = 0; i < n.map.size(); ++i)
                out += (i ? ", " : "") + quote(n.map[i].first) + ": " + flow_node(*n.map[i].second, f);
            return out + "}";
        }
    }
    return "~";
}
}  // namespace

std::string Params::flow(std::string_view key, const std::function<std::string(const std::string&)>& map_scalar) {
    node_->queried.emplace_back(key);
    Node* n = node_->find(key);
    if (!n) return "~";
    n->read = true;
    return flow_node(*n, map_scalar);
}

std::vector<std::string> Params::keys() const {
    std::vector<std::string> out;
    for (const auto& [k, v] : node_->map) out.push_back(k);
    return out;
}

Location Params::location(std::string_view key) const {
    if (!key.empty())
        if (Node* n = node_->find(key)) return n->loc;
    return node_->loc;
}

namespace {
void map_node(Node& n, const std::function<std::string(const std::string&, const Location&)>& f) {
    if (n.kind == Node::kScalar) n.scalar = f(n.scalar, n.loc);
    for (auto& i : n.items) map_node(*i, f);
    for (auto& [k, v] : n.map) map_node(*v, f);
}
}  // namespace

void Params::map_scalars(const std::function<std::string(const std::string&, const Location&)>& f) {
    map_node(*node_, f);
}

void Params::ignore(std::string_view key) {
    node_->queried.emplace_back(key);
    if (Node* n = node_->find(key)) n->read = true;
}

void Params::add_error(std::string_view key, std::string_view message) {
    tree_->errors.push_back(fmt::format("{}: {}: {}", location(key).str(), join_path(path_, key), message));
}

std::vector<std::string> Params::errors() const { return tree_->errors; }

Result<void> Params::finish() const {
    std::vector<std::string> lines = tree_->errors;
    std::vector<std::pair<Location, std::string>> unread;
    collect_unread(*tree_->root, "", unread);
    for (auto& [loc, text] : unread) lines.push_back(std::move(text));
    if (lines.empty()) return ok();
    std::string msg;
    for (const auto& l : lines) msg += (msg.empty() ? "" : "\n") + l;
    return Error{msg};
}

std::string Params::dump_read() const {
    std::string out;
    dump_node(*node_, path_, out);
    return out;
}

std::optional<uint64_t> parse_bytes(std::string_view text) {
    size_t i = 0;
    while (i < text.size() && text[i] == ' ') ++i;
    const char* b = text.data() + i;
    const char* e = text.data() + text.size();
    uint64_t v = 0;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p == b) return std::nullopt;
    std::string unit(p, e);
    unit.erase(std::remove(unit.begin(), unit.end(), ' '), unit.end());
    uint64_t mul = 1;
    if (unit.empty() || unit == "B") mul = 1;
    else if (unit == "KiB" || unit == "K" || unit == "k") mul = 1ull << 10;
    else if (unit == "MiB" || unit == "M") mul = 1ull << 20;
    else if (unit == "GiB" || unit == "G") mul = 1ull << 30;
    else if (unit == "KB" || unit == "kB") mul = 1000;
    else if (unit == "MB") mul = 1000 * 1000;
    else if (unit == "GB") mul = 1000ull * 1000 * 1000;
    else return std::nullopt;
    if (v > std::numeric_limits<uint64_t>::max() / mul) return std::nullopt;
    return v * mul;
}

#define HOLO_PARAMS_INSTANTIATE(T)                                                              \
    template T Params::get<T>(std::string_view, T);                                            \
    template std::vector<T> Params::get_list<T>(std::string_view, std::vector<T>,              \
                                                std::optional<size_t>);
#define HOLO_PARAMS_INSTANTIATE_NUM(T)                                                          \
    HOLO_PARAMS_INSTANTIATE(T)                                                                  \
    template T Params::get<T>(std::string_view, T, Range<T>);                                  \
    template std::vector<T> Params::get_list<T>(std::string_view, std::vector<T>,              \
                                                std::optional<size_t>, Range<T>);

HOLO_PARAMS_INSTANTIATE(bool)
HOLO_PARAMS_INSTANTIATE(std::string)
HOLO_PARAMS_INSTANTIATE_NUM(short)
HOLO_PARAMS_INSTANTIATE_NUM(unsigned short)
HOLO_PARAMS_INSTANTIATE_NUM(int)
HOLO_PARAMS_INSTANTIATE_NUM(long)
HOLO_PARAMS_INSTANTIATE_NUM(long long)
HOLO_PARAMS_INSTANTIATE_NUM(unsigned)
HOLO_PARAMS_INSTANTIATE_NUM(unsigned long)
HOLO_PARAMS_INSTANTIATE_NUM(unsigned long long)
HOLO_PARAMS_INSTANTIATE_NUM(float)
HOLO_PARAMS_INSTANTIATE_NUM(double)

}  // namespace holo
