#include "shared/launch/model.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <poll.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "msgs/all.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"

namespace holo::launch {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxIncludeDepth = 8;
/// Files read per launch (the top file and every include, counted each time): an include tree
/// fanning out 8 deep would otherwise read without end.
constexpr int kMaxFileLoads = 1000;
/// Longest value a substitution may produce: arguments defined from earlier ones could otherwise
/// double with each line.
constexpr size_t kMaxExpandedBytes = 64 * 1024;

bool valid_name(const std::string& s) {
    if (s.empty()) return false;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
    return true;
}

struct Scope {
    std::map<std::string, std::string> vars;
    std::string dirname;  ///< directory of the file being read
};

class Loader {
public:
    Loader(LaunchModel& m, const LoadOptions& o) : model_(m), options_(o) {}

    /// `shown`: the path as the including file wrote it ("" for the top file).
    void load_file(const std::string& path, const std::string& shown, const std::map<std::string, std::string>& given,
                   const Location& from, int depth, bool top) {
        if (depth > kMaxIncludeDepth) {
            error(from, fmt::format("include nested deeper than {} (a cycle?)", kMaxIncludeDepth));
            return;
        }
        if (++loads_ > kMaxFileLoads) {
            if (loads_ == kMaxFileLoads + 1)
                error(from, fmt::format("more than {} launch files read (includes fanning out?)", kMaxFileLoads));
            return;
        }
        std::error_code ec;  // the error_code overloads: nothing here throws
        std::string canon = fs::weakly_canonical(path, ec).string();
        if (ec) canon = path;
        for (const auto& s : stack_)
            if (s == canon) {
                error(from, fmt::format("include cycle: {} includes itself", path));
                return;
            }
        Result<std::string> text = read_text(path);
        if (!text) {
            if (top) errors_.push_back(fmt::format("{}: no such launch file", path));
            else error(from, fmt::format("include: no such launch file '{}' (resolved to {})", shown, path));
            return;
        }
        auto loaded = Params::from_string(*text, path);
        if (!loaded) {
            errors_.push_back(from.file.empty() ? loaded.error().message
                                                : fmt::format("{}: {}", from.str(), loaded.error().message));
            return;
        }
        stack_.push_back(canon);
        Params root = std::move(loaded).value();
        Scope scope;
        scope.dirname = fs::path(path).parent_path().string();
        if (scope.dirname.empty()) scope.dirname = ".";
        std::set<std::string> used_given;
        if (!root.has("launch"))
            error(root.location(), "expected a top-level `launch:` list of entries (arg, include, topic, node)");
        else if (root.kind("launch") != Params::Kind::kList)
            root.add_error("launch", fmt::format("expected a list of entries (arg, include, topic, node), found {}",
                                                 root.kind("launch") == Params::Kind::kNull ? "nothing" : "a scalar or map"));
        for (Params entry : root.sub_list("launch")) {
            const auto keys = entry.keys();
            if (keys.size() != 1) {
                entry.add_error("", fmt::format("each launch entry is a map with exactly one key (arg, include, topic "
                                                "or node), found {} keys", keys.size()));
                for (const auto& k : keys) entry.ignore(k);
                continue;
            }
            const std::string& kind = keys[0];
            if (kind == "arg") {
                read_arg(entry.sub("arg"), scope, given, used_given, top);
            } else if (kind == "include") {
                read_include(entry.sub("include"), scope, depth);
            } else if (kind == "topic") {
                Params t = entry.sub("topic");
                substitute(t, scope);
                read_topic(t);
            } else if (kind == "node") {
                Params n = entry.sub("node");
                substitute(n, scope);
                read_node(n, scope);
            } else {
                entry.add_error(kind, "unknown entry; expected one of {arg, include, topic, node}");
                entry.ignore(kind);
            }
        }
        for (const auto& [k, v] : given)
            if (!used_given.count(k)) {
                std::string declared;
                for (const auto& [dk, dv] : scope.vars) declared += (declared.empty() ? "" : ", ") + dk;
                error(top ? Location{"command line"} : from,
                      fmt::format("argument '{}' is not declared by {} (declared: {})", k, path,
                                  declared.empty() ? "none" : declared));
            }
        if (top) model_.args = scope.vars;
        if (top && root.has("shm_group")) read_shm_group(root);
        if (auto r = root.finish(); !r) errors_.push_back(r.error().message);
        stack_.pop_back();
    }

    std::vector<std::string>& errors() { return errors_; }

private:
    /// `shm_group: NAME|GID` (top file only): the segments are shared with that group (0660).
    void read_shm_group(Params& root) {
        const std::string group = root.get("shm_group", std::string());
        auto access = shm::group_access(group);
        if (!access) {
            root.add_error("shm_group", fmt::format("expected a group this user belongs to (a name or a gid): {}",
                                                    access.error().message));
            return;
        }
        model_.shm_group = group;
        model_.shm_access = *access;
    }

    Result<std::string> read_text(const std::string& path) {
        if (options_.read_file) return options_.read_file(path);
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) return make_error("{}: no such file", path);
        std::ifstream in(path, std::ios::binary);
        if (!in) return make_error("{}: cannot read", path);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }

    void error(const Location& loc, const std::string& msg) {
        errors_.push_back(loc.file.empty() ? msg : fmt::format("{}: {}", loc.str(), msg));
    }

    /// $(var NAME), $(env NAME [DEFAULT]), $(dirname).
    std::string expand(const std::string& text, const Location& loc, const Scope& scope) {
        std::string out;
        size_t i = 0;
        while (i < text.size()) {
            const size_t at = text.find("$(", i);
            if (at == std::string::npos) {
                out += text.substr(i);
                break;
            }
            out += text.substr(i, at - i);
            const size_t end = text.find(')', at);
            if (end == std::string::npos) {
                error(loc, fmt::format("unterminated substitution in '{}'", text));
                return text;
            }
            std::istringstream words(text.substr(at + 2, end - at - 2));
            std::string verb, a, b;
            words >> verb >> a;
            std::getline(words, b);
            if (!b.empty() && b[0] == ' ') b.erase(0, 1);
            if (verb == "var") {
                auto it = scope.vars.find(a);
                if (it == scope.vars.end()) {
                    std::string declared;
                    for (const auto& [k, v] : scope.vars) declared += (declared.empty() ? "" : ", ") + k;
                    error(loc, fmt::format("$(var {}): no argument '{}' declared before this line (declared: {})",
                                           a, a, declared.empty() ? "none" : declared));
                } else {
                    out += it->second;
                }
            } else if (verb == "env") {
                const char* v = std::getenv(a.c_str());
                if (v) out += v;
                else if (!b.empty()) out += b;
                else error(loc, fmt::format("$(env {}): environment variable not set and no default given", a));
            } else if (verb == "dirname") {
                out += scope.dirname;
            } else {
                error(loc, fmt::format("unknown substitution '$({} ...)'; expected $(var NAME), $(env NAME "
                                       "[DEFAULT]) or $(dirname)", verb));
            }
            i = end + 1;
            if (out.size() > kMaxExpandedBytes) {
                error(loc, fmt::format("substitutions in '{}' expand to more than {} bytes",
                                       text.substr(0, 60), kMaxExpandedBytes));
                return text;
            }
        }
        return out;
    }

    void substitute(Params& p, const Scope& scope) {
        p.map_scalars([&](const std::string& s, const Location& loc) {
            return s.find("$(") == std::string::npos ? s : expand(s, loc, scope);
        });
    }

    std::string resolve(const std::string& file, const Scope& scope) {
        fs::path p(file);
        if (p.is_absolute()) return p.lexically_normal().string();
        return (fs::path(scope.dirname) / p).lexically_normal().string();
    }

    /// A condition value (`if:`, `unless:`, `expect_writer:`) after substitution: exactly true,
    /// false, 1 or 0, as ROS 2 launch's conditions; anything else is an error at that key (and
    /// counts as true, so the rest of the entry is still checked).
    bool condition(Params& p, const char* key, bool def) {
        if (p.kind(key) == Params::Kind::kMissing) return def;
        if (p.kind(key) != Params::Kind::kScalar) {
            p.add_error(key, fmt::format("expected one of {{true, false, 1, 0}} (e.g. \"$(var x)\"), found {}",
                                         p.kind(key) == Params::Kind::kNull ? "nothing" : "a list or map"));
            p.ignore(key);
            return true;
        }
        const std::string v = p.get<std::string>(key, "");
        if (v == "true" || v == "1") return true;
        if (v == "false" || v == "0") return false;
        p.add_error(key, fmt::format("expected one of {{true, false, 1, 0}}, found '{}'", v));
        return true;
    }

    /// A boolean key of a node (`respawn`, `wait_ready`, `lockstep`): the same strict values as a
    /// condition, {true, false, 1, 0}; YAML 1.1's yes/no/on/off and any other spelling are an
    /// error at the key (and leave the default).
    bool flag(Params& p, const char* key, bool def) {
        if (p.kind(key) == Params::Kind::kMissing) return def;
        if (p.kind(key) != Params::Kind::kScalar) {
            p.add_error(key, fmt::format("expected one of {{true, false, 1, 0}}, found {}",
                                         p.kind(key) == Params::Kind::kNull ? "nothing" : "a list or map"));
            p.ignore(key);
            return def;
        }
        const std::string v = p.get<std::string>(key, "");
        if (v == "true" || v == "1") return true;
        if (v == "false" || v == "0") return false;
        p.add_error(key, fmt::format("expected one of {{true, false, 1, 0}}, found '{}'", v));
        return def;
    }

    /// `args:` of a node: a list of strings, none with a NUL byte (argv cannot carry one: the
    /// argument would be cut there).
    std::vector<std::string> read_args(Params& p) {
        std::vector<std::string> args = p.get_list<std::string>("args", {});
        for (size_t k = 0; k < args.size(); ++k)
            if (args[k].find('\0') != std::string::npos)
                p.add_error("args", fmt::format("argument {} contains a NUL byte (a command-line argument ends at "
                                                "the first NUL); found '{}'", k, args[k].substr(0, args[k].find('\0'))));
        return args;
    }

    /// `if:` / `unless:` of a node, include or topic entry: whether the entry takes part.
    bool active(Params& p) {
        const bool on_if = condition(p, "if", true);
        const bool on_unless = !condition(p, "unless", false);
        if (p.has("if") && p.has("unless"))
            p.add_error("unless", "an entry takes `if:` or `unless:`, not both");
        return on_if && on_unless;
    }

    void skip(const char* kind, const std::string& name, const Location& loc) {
        model_.skipped.push_back(fmt::format("{} {} ({})", kind, name, loc.str()));
    }

    void read_arg(Params a, Scope& scope, const std::map<std::string, std::string>& given,
                  std::set<std::string>& used, bool top) {
        substitute(a, scope);
        const std::string name = a.get<std::string>("name", "");
        const bool has_default = a.has("default");
        const std::string def = a.get<std::string>("default", "");
        (void)a.get<std::string>("description", "");
        if (!valid_name(name)) {
            a.add_error("name", fmt::format("expected an argument name of [A-Za-z0-9_-], found '{}'", name));
            return;
        }
        auto it = given.find(name);
        if (it != given.end()) {
            scope.vars[name] = it->second;
            used.insert(name);
        } else if (has_default) {
            scope.vars[name] = def;
        } else {
            error(a.location(), fmt::format("argument '{}' has no default and was not given (pass {}:=VALUE{})",
                                            name, name, top ? " on the command line" : " in the include's args"));
            scope.vars[name] = "missing_arg_" + name;  // a valid placeholder: no follow-on errors
        }
    }

    void read_include(Params inc, const Scope& scope, int depth) {
        substitute(inc, scope);
        const bool on = active(inc);
        const std::string file = inc.get<std::string>("file", "");
        std::map<std::string, std::string> args;
        Params a = inc.sub("args");
        for (const auto& k : a.keys()) args[k] = a.get<std::string>(k, "");
        if (file.empty()) {
            inc.add_error("file", "expected the path of the launch file to include");
            return;
        }
        // A disabled include is not read (as in ROS 2): its file may not even exist then.
        if (!on) return skip("include", file, inc.location());
        load_file(resolve(file, scope), file, args, inc.location("file"), depth + 1, false);
    }

    void read_topic(Params t) {
        TopicDecl d;
        const bool on = active(t);
        d.expect_writer = condition(t, "expect_writer", true);
        d.loc = t.location();
        d.name = t.get<std::string>("name", "");
        d.type = t.get<std::string>("type", "");
        d.type_loc = t.location("type");
        d.slot_size = t.get_bytes("slot_size", 0, {1, uint64_t{1} << 30});  // the ring's limit
        d.slots = t.get<uint32_t>("slots", 0, Range<uint32_t>{ring::kMinSlots, ring::kMaxSlots});
        if (!t.has("slot_size")) t.add_error("", "topic needs slot_size (bytes per slot, e.g. 64KiB or 2MiB)");
        if (d.type.empty()) t.add_error("", "topic needs a type (a message type name such as holo/Blob)");
        if (auto n = ring::segment_name("check", d.name); !n)
            t.add_error("name", fmt::format("bad topic name '{}': {}", d.name, n.error().message));
        // A disabled entry is checked but joins nothing: `if:` and `unless:` twins may share a name.
        if (!on) return skip("topic", d.name, d.loc);
        for (const auto& other : model_.topics)
            if (other.name == d.name && !d.name.empty())
                t.add_error("name", fmt::format("topic '{}' is declared twice (first at {})", d.name, other.loc.str()));
        model_.topics.push_back(std::move(d));
    }

    void emit_params(Params m, const std::string& path, NodeDecl& n) {
        for (const auto& key : m.keys()) {
            // The node receives `dotted.path:=value` (found with the fuzz target's read-back check,
            // on hand-written inputs: an empty key made the node refuse it, a key with ':=' split
            // elsewhere and meant something else).
            if (key.empty() || key.find('.') != std::string::npos || key.find(":=") != std::string::npos) {
                m.add_error(key, fmt::format("parameter name '{}' cannot be passed to the node: it must be non-empty "
                                             "and contain neither '.' (nested keys are maps) nor ':='", key));
                m.ignore(key);
                continue;
            }
            if (m.kind(key) == Params::Kind::kMap) {
                emit_params(m.sub(key), path + key + ".", n);
                continue;
            }
            const std::string arg = path + key + ":=" + m.flow(key);
            if (arg.find('\0') != std::string::npos) {
                // argv cannot carry a NUL: the node would read the value cut short (found by the
                // fuzz target's read-back check).
                std::string shown;  // the NUL written as \0, so the message is not cut there either
                for (char c : path + key) shown += c == '\0' ? std::string("\\0") : std::string(1, c);
                m.add_error(key.find('\0') == std::string::npos ? key : "",
                            fmt::format("a parameter contains a NUL byte (a command-line argument ends at the first "
                                        "NUL); found '{}' ({})", arg.substr(0, arg.find('\0')), shown));
                continue;
            }
            const Location loc = m.location(key);
            n.param_args.push_back("--origin");
            n.param_args.push_back(fmt::format("{}:{}", loc.file, loc.line));
            n.param_args.push_back("--param");
            n.param_args.push_back(arg);
        }
    }

    void read_node(Params p, const Scope& scope) {
        NodeDecl n;
        const bool on = active(p);
        n.loc = p.location();
        n.name = p.get<std::string>("name", "");
        n.executable = p.get<std::string>("executable", "");
        n.exe_loc = p.location("executable");
        if (!valid_name(n.name))
            p.add_error("name", fmt::format("expected a node name of [A-Za-z0-9_-], found '{}'", n.name));
        if (n.executable.empty()) p.add_error("", "node needs an executable (e.g. demo_publisher for bin/holo_demo_publisher)");
        for (const auto& other : model_.nodes)
            if (on && other.name == n.name && !n.name.empty())
                p.add_error("name", fmt::format("node '{}' is declared twice (first at {})", n.name, other.loc.str()));
        const std::string bin = options_.bin_dir.empty() ? self_dir() : options_.bin_dir;
        n.exe_path = bin + "/holo_" + n.executable;
        n.params_file_shown = p.get<std::string>("params_file", "");
        n.params_file_loc = p.location("params_file");
        if (!n.params_file_shown.empty()) n.params_file = resolve(n.params_file_shown, scope);
        if (p.kind("params") != Params::Kind::kMissing) {
            if (p.kind("params") == Params::Kind::kMap) emit_params(p.sub("params"), "", n);
            else if (p.kind("params") != Params::Kind::kNull) p.add_error("params", "expected a map of parameters");
            p.ignore("params");
        }
        if (p.kind("remap") == Params::Kind::kList) {
            for (const auto& s : p.get_list<std::string>("remap", {})) {
                const size_t at = s.find(":=");
                if (at == std::string::npos || at == 0 || at + 2 == s.size()) {
                    p.add_error("remap", fmt::format("expected port:=topic, found '{}'", s));
                    continue;
                }
                n.remaps.push_back({s.substr(0, at), s.substr(at + 2), p.location("remap")});
            }
        } else if (p.kind("remap") == Params::Kind::kMap) {
            Params r = p.sub("remap");
            for (const auto& k : r.keys()) n.remaps.push_back({k, r.get<std::string>(k, ""), r.location(k)});
        } else if (p.has("remap")) {
            p.add_error("remap", "expected a list of \"port:=topic\" or a map port: topic");
            p.ignore("remap");
        }
        n.respawn.enabled = flag(p, "respawn", n.respawn.enabled);
        n.respawn.delay_s = p.get("respawn_delay_s", n.respawn.delay_s, Range<double>{0.0, 3600.0});
        n.respawn.max_delay_s = p.get("respawn_max_delay_s", n.respawn.max_delay_s, Range<double>{0.0, 3600.0});
        n.respawn.max_restarts = p.get("respawn_max", n.respawn.max_restarts, Range<int>{0, 1000000});
        n.respawn.window_s = p.get("respawn_window_s", n.respawn.window_s, Range<double>{0.1, 86400.0});
        n.wait_ready = flag(p, "wait_ready", n.wait_ready);
        n.ready_timeout_s = p.get("ready_timeout_s", n.ready_timeout_s, Range<double>{0.1, 3600.0});
        n.watchdog_s = p.get("watchdog_s", n.watchdog_s, Range<double>{0.0, 86400.0});
        n.lockstep = flag(p, "lockstep", n.lockstep);
        n.log_level = p.get_choice("log_level", n.log_level, {"debug", "info", "warn", "error"});
        n.timing_topic = p.get<std::string>("timing_topic", "");
        n.shutdown_on_exit = p.get_choice("on_exit", "ignore", {"ignore", "shutdown"}) == "shutdown";
        n.extra_args = read_args(p);
        read_declared(p, "writes", PortDirection::kOut, n);
        read_declared(p, "reads", PortDirection::kIn, n);
        if (!on) return skip("node", n.name, n.loc);
        model_.nodes.push_back(std::move(n));
    }

    /// `writes:` / `reads:`: a map `topic: type`, or a list of one-pair maps `[topic: type, ...]`.
    void read_declared(Params& p, const char* key, PortDirection dir, NodeDecl& n) {
        auto add = [&](Params m) {
            for (const auto& topic : m.keys()) {
                const std::string type = m.get<std::string>(topic, "");
                if (type.empty()) {
                    m.add_error(topic, "expected a message type name (e.g. holo/RgbdFrame) for this topic");
                    continue;
                }
                n.declared.push_back({topic, type, dir, m.location(topic)});
            }
        };
        switch (p.kind(key)) {
            case Params::Kind::kMissing: return;
            case Params::Kind::kNull: p.ignore(key); return;
            case Params::Kind::kMap: add(p.sub(key)); return;
            case Params::Kind::kList:
                for (Params item : p.sub_list(key)) add(item);
                return;
            case Params::Kind::kScalar:
                p.add_error(key, "expected a map `topic: type` or a list `[topic: type, ...]`");
                p.ignore(key);
                return;
        }
    }

    LaunchModel& model_;
    const LoadOptions& options_;
    std::vector<std::string> errors_;
    std::vector<std::string> stack_;
    int loads_ = 0;
};

std::string join_errors(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : "\n") + e;
    return out;
}

}  // namespace

std::string self_dir() {
    std::error_code ec;
    fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return ".";
    return p.parent_path().string();
}

Result<LaunchModel> load(const std::string& file, const LoadOptions& options) {
    LaunchModel m;
    m.file = file;
    m.name = fs::path(file).stem().string();
    std::map<std::string, std::string> given;
    std::vector<std::string> errors;
    for (const auto& a : options.arg_overrides) {
        const size_t at = a.find(":=");
        if (at == std::string::npos || at == 0) {
            errors.push_back(fmt::format("command line: expected name:=value, found '{}'", a));
            continue;
        }
        given[a.substr(0, at)] = a.substr(at + 2);
    }
    std::error_code ec;
    Loader loader(m, options);
    loader.load_file(file, "", given, Location{}, 0, true);
    for (auto& e : loader.errors()) errors.push_back(std::move(e));
    if (!errors.empty()) return Error{join_errors(errors)};
    return m;
}

Result<std::vector<PortDecl>> describe(const std::string& exe_path) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return make_error("{}: pipe: {}", exe_path, std::strerror(errno));
    process::SpawnOptions o;
    o.argv = {exe_path, "--describe"};
    o.stdout_to = process::Output::descriptor(fds[1]);
    auto child = process::spawn(o);  // SIGTERM, then SIGKILL after 5 s, on any early return
    close(fds[1]);
    if (!child) {
        close(fds[0]);
        return make_error("{}: cannot run --describe: {}", exe_path, child.error().message);
    }
    std::string out;
    char buf[4096];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    bool eof = false;
    while (true) {
        pollfd pfd{fds[0], POLLIN, 0};
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        const int pr = poll(&pfd, 1, static_cast<int>(left.count()));
        if (pr < 0 && errno == EINTR) continue;
        if (pr <= 0) break;
        const ssize_t n = read(fds[0], buf, sizeof(buf));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            eof = n == 0;
            break;
        }
        out.append(buf, static_cast<size_t>(n));
    }
    close(fds[0]);
    // After EOF the child is exiting; without it, it is stuck and gets killed.
    const process::ExitStatus status = eof ? child->wait() : child->wait_for(std::chrono::milliseconds(0));
    if (status.running()) {
        child->kill();
        return make_error("{} --describe did not finish within 10 s", exe_path);
    }
    if (!status.success()) return make_error("{} --describe failed (status {})", exe_path, status.raw);
    std::vector<PortDecl> ports;
    std::istringstream lines(out);
    std::string line;
    while (std::getline(lines, line)) {
        std::istringstream w(line);
        std::string tag, name, dir, type, hash, mode;
        uint32_t version = 0;
        size_t size = 0;
        if (!(w >> tag) || tag != "port") continue;
        if (!(w >> name >> dir >> type >> version >> hash >> size >> mode) || (dir != "in" && dir != "out"))
            return make_error("{} --describe printed a malformed line: '{}'", exe_path, line);
        PortDecl p;
        p.name = name;
        p.direction = dir == "in" ? PortDirection::kIn : PortDirection::kOut;
        p.type_name = type;
        p.version = version;
        p.type_hash = std::strtoull(hash.c_str(), nullptr, 16);
        p.fixed_size = size;
        p.mode = mode == "lockstep" ? ReadMode::kLockstep : ReadMode::kLive;
        ports.push_back(std::move(p));
    }
    return ports;
}

std::string topic_of(const NodeDecl& n, const std::string& port) {
    for (const auto& r : n.remaps)
        if (r.port == port) return r.topic;
    return n.name + "/" + port;
}

std::optional<PortDecl> message_type(std::string_view type_name) {
    // Every message type in msgs/ (msgs/all.hpp; the launcher needs version, hash and size for
    // topics that only `writes:`/`reads:` entries touch).
    std::optional<PortDecl> found;
    msgs::visit_message_type(type_name, [&]<typename M>() { found = output<M>(""); });
    return found;
}

std::string known_message_types() {
    std::string names;
    msgs::for_each_message_type([&]<typename M>() {
        if (!names.empty()) names += ", ";
        names += M::kTypeName;
    });
    return names;
}

std::vector<Binding> bindings(const NodeDecl& n) {
    std::vector<Binding> out;
    if (n.ports_known)
        for (const auto& p : n.ports) {
            Binding b;
            b.topic = topic_of(n, p.name);
            b.who = fmt::format("{}.{}", n.name, p.name);
            b.port = p;
            b.loc = n.loc;
            for (const auto& r : n.remaps)
                if (r.port == p.name) b.loc = r.loc;
            out.push_back(std::move(b));
        }
    for (const auto& d : n.declared) {
        Binding b;
        b.topic = d.topic;
        b.who = fmt::format("{}.{}[{}]", n.name, d.direction == PortDirection::kOut ? "writes" : "reads", d.topic);
        b.declared = true;
        b.loc = d.loc;
        if (auto t = message_type(d.type)) {
            b.port = *t;
        } else {
            b.known_type = false;
            b.port.type_name = d.type;
        }
        b.port.name = d.topic;
        b.port.direction = d.direction;
        out.push_back(std::move(b));
    }
    return out;
}

void check_graph(const LaunchModel& model, std::vector<std::string>& errors) {
    auto err = [&](const Location& loc, const std::string& msg) { errors.push_back(fmt::format("{}: {}", loc.str(), msg)); };
    struct End {
        std::string who;
        Location loc;
    };
    std::map<std::string, std::vector<End>> writers, readers;
    bool any_unknown = false;  // a node whose ports are unknown might be a topic's writer
    for (const auto& n : model.nodes) {
        any_unknown = any_unknown || !n.ports_known;
        if (n.ports_known)
            for (const auto& r : n.remaps) {
                bool found = false;
                std::string names;
                for (const auto& p : n.ports) {
                    found = found || p.name == r.port;
                    names += (names.empty() ? "" : ", ") + p.name;
                }
                if (!found)
                    err(r.loc, fmt::format("node '{}' ({}) has no port '{}' to remap (ports: {})", n.name, n.executable,
                                           r.port, names.empty() ? "none" : names));
            }
        for (const auto& b : bindings(n)) {
            const PortDecl& p = b.port;
            const bool out = p.direction == PortDirection::kOut;
            (out ? writers : readers)[b.topic].push_back({b.who, b.loc});
            if (!b.known_type) {
                err(b.loc, fmt::format("node '{}' {} topic '{}' as '{}', which is no message type (known: {})", n.name,
                                       out ? "writes" : "reads", b.topic, p.type_name, known_message_types()));
                continue;
            }
            const TopicDecl* t = nullptr;
            for (const auto& td : model.topics)
                if (td.name == b.topic) t = &td;
            if (!t) {
                if (b.declared)
                    err(b.loc, fmt::format("node '{}' {}: {} {}, a topic no `topic:` entry declares", n.name,
                                           out ? "writes" : "reads", b.topic, p.type_name));
                else
                    err(b.loc, fmt::format("node '{}' port '{}' ({} {}) is bound to topic '{}', which no `topic:` "
                                           "entry declares", n.name, p.name, out ? "output" : "input", p.type_name,
                                           b.topic));
                continue;
            }
            if (t->type != p.type_name) {
                if (b.declared)
                    err(b.loc, fmt::format("type mismatch: node '{}' {} {} as {}, but topic '{}' (declared at {}) "
                                           "carries {}", n.name, out ? "writes" : "reads", b.topic, p.type_name,
                                           b.topic, t->type_loc.str(), t->type));
                else
                    err(b.loc, fmt::format("type mismatch: node '{}' port '{}' {} {}, but topic '{}' (declared at {}) "
                                           "carries {}", n.name, p.name, out ? "writes" : "reads", p.type_name,
                                           b.topic, t->type_loc.str(), t->type));
            } else if (t->slot_size < p.fixed_size) {
                err(t->loc, fmt::format("topic '{}': slot_size {} is smaller than {} ({} bytes)", b.topic, t->slot_size,
                                        p.type_name, p.fixed_size));
            }
        }
        if (!n.timing_topic.empty()) {
            writers[n.timing_topic].push_back({fmt::format("{}.timing_topic", n.name), n.loc});
            const TopicDecl* t = nullptr;
            for (const auto& td : model.topics)
                if (td.name == n.timing_topic) t = &td;
            if (!t)
                err(n.loc, fmt::format("node '{}': timing_topic '{}' is not declared by any `topic:` entry", n.name,
                                       n.timing_topic));
            else if (t->type != msgs::NodeTiming::kTypeName)
                err(n.loc, fmt::format("node '{}': timing_topic '{}' must carry {}, it is declared as {}", n.name,
                                       n.timing_topic, msgs::NodeTiming::kTypeName, t->type));
        }
    }
    for (const auto& t : model.topics) {
        const auto& w = writers[t.name];
        if (w.empty()) {
            if (!any_unknown && t.expect_writer) {
                std::string rd;
                for (const auto& r : readers[t.name]) rd += (rd.empty() ? "" : ", ") + r.who;
                err(t.loc, fmt::format("topic '{}' has no writer (read by: {}){}", t.name, rd.empty() ? "nobody" : rd,
                                       rd.empty() ? "" : "; a node that opens its rings itself (e.g. bag_player) "
                                                         "declares them with `writes:`; a topic whose writer is "
                                                         "conditional says `expect_writer:`"));
            }
        } else if (w.size() > 1) {
            std::string ws;
            for (const auto& b : w) ws += fmt::format("{}{} ({})", ws.empty() ? "" : ", ", b.who, b.loc.str());
            err(t.loc, fmt::format("topic '{}' has {} writers: {}; a topic has exactly one", t.name, w.size(), ws));
        }
    }
}

Result<void> validate(LaunchModel& model) {
    std::vector<std::string> errors;
    auto err = [&](const Location& loc, const std::string& msg) { errors.push_back(fmt::format("{}: {}", loc.str(), msg)); };
    std::map<std::string, Result<std::vector<PortDecl>>> described;
    std::error_code ec;
    for (auto& n : model.nodes) {
        n.ports_known = false;
        bool runnable = true;
        if (access(n.exe_path.c_str(), X_OK) != 0) {
            err(n.exe_loc, fmt::format("node '{}': executable '{}' not found: no {} (build it, or check the name)",
                                       n.name, n.executable, n.exe_path));
            runnable = false;
        }
        if (!n.params_file.empty() && !fs::is_regular_file(n.params_file, ec))
            err(n.params_file_loc, fmt::format("node '{}': params_file '{}' not found (resolved to {})", n.name,
                                               n.params_file_shown, n.params_file));
        if (!runnable) continue;
        auto it = described.find(n.exe_path);
        if (it == described.end()) it = described.emplace(n.exe_path, describe(n.exe_path)).first;
        if (!it->second) {
            err(n.exe_loc, fmt::format("node '{}': {}", n.name, it->second.error().message));
            continue;
        }
        n.ports = it->second.value();
        n.ports_known = true;
    }
    check_graph(model, errors);
    if (errors.empty()) check_shm_budget(model, errors);
    if (!errors.empty()) return Error{join_errors(errors)};
    return ok();
}

uint32_t slot_count(const LaunchModel& model, const TopicDecl& t) {
    if (t.slots) return t.slots;
    uint32_t readers = 0;
    for (const auto& n : model.nodes)
        for (const auto& b : bindings(n))
            if (b.topic == t.name && b.port.direction == PortDirection::kIn) ++readers;
    // Two more than the graph needs, so `holo topic hz/echo` can attach without breaking the rule.
    return std::min(ring::kMaxSlots, ring::recommended_slot_count(readers + 2));
}

void check_shm_budget(const LaunchModel& model, std::vector<std::string>& errors) {
    // Against the size of /dev/shm, not its free space: what other programs hold now changes from
    // one run to the next (the launch checks the free space when it creates the rings), while a
    // launch that needs more than the whole tmpfs can never run.
    struct statvfs fs {};
    if (statvfs(std::string(shm::kShmDir).c_str(), &fs) != 0) return;  // no /dev/shm: the launch reports it
    const uint64_t capacity = static_cast<uint64_t>(fs.f_blocks) * fs.f_frsize;
    uint64_t total = 0, largest = 0;
    const TopicDecl* big = nullptr;
    for (const auto& t : model.topics) {
        ring::TopicSpec spec;
        spec.topic = t.name;
        spec.slot_size = t.slot_size;
        spec.slot_count = slot_count(model, t);
        const uint64_t b = ring::segment_bytes(spec);
        total += b;
        if (b >= largest) largest = b, big = &t;
    }
    if (!big || total <= capacity) return;
    errors.push_back(fmt::format("{}: topic '{}': the launch's rings need {:.1f} MiB of shared memory in total (this "
                                 "one {:.1f} MiB: {} slots of {} bytes), more than the {:.1f} MiB {} holds; lower "
                                 "slot_size or slots", big->loc.str(), big->name, static_cast<double>(total) / 1048576.0,
                                 static_cast<double>(largest) / 1048576.0, slot_count(model, *big), big->slot_size,
                                 static_cast<double>(capacity) / 1048576.0, shm::kShmDir));
}

}  // namespace holo::launch
