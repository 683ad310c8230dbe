#pragma once
// Argument parsing for every `holo` verb, on CLI11: one place for the conventions the verbs share.
//   - `--help` (or `-h`) anywhere, also after a sub-verb, prints that verb's usage to stdout and
//     exits 0;
//   - a usage error (unknown option, missing argument, a value that is not what the option
//     takes) prints "holo VERB: <option>: <what was expected>, found '<text>'" and a pointer to
//     --help on stderr and exits 2 (kExitUsage);
//   - options of the verb (e.g. --socket) are accepted before and after its sub-verb.
//
//   CLI::App app{"list, restart, stop and start the nodes of a running launch", "holo node"};
//   holo::cli::configure(app);
//   double timeout = 60;
//   app.add_option("--timeout", timeout, "...")->check(holo::cli::positive_seconds());
//   if (auto code = holo::cli::parse(app, argc, argv)) return *code;

#include <CLI/CLI.hpp>
#include <climits>
#include <optional>
#include <string>

namespace holo::cli {

inline constexpr int kExitUsage = 2;

/// The project's help layout ("usage:" first line, wide option column) and settings: sub-verbs
/// take their parent's options (fallthrough), and the help flag is on every sub-verb.
void configure(CLI::App& app);

/// Adds a sub-verb configured as configure() does.
CLI::App* add_verb(CLI::App& app, const std::string& name, const std::string& what);

/// Parses argv. nullopt: go on. Otherwise the exit code main returns at once: 0 after --help
/// (usage printed to stdout), kExitUsage after a usage error (message on stderr).
std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);

/// Checks on option values, each with a message "expected ..., found '<text>'".
/// A number of seconds > 0.
CLI::Validator positive_seconds();
/// A number of seconds >= 0.
CLI::Validator nonnegative_seconds();
/// A whole number > 0.
CLI::Validator positive_count();
/// A number > 0 (no unit).
CLI::Validator positive_number();
/// A whole number in [min, max].
CLI::Validator whole_number(long long min, long long max = LLONG_MAX);
/// "key:=value" with a non-empty key.
CLI::Validator assignment();

/// Which running launch a verb talks to (its control socket): --launch NAME or --socket PATH,
/// else the only running launch (shared/launch/control.hpp, select_socket).
struct LaunchTarget {
    std::string launch_name;
    std::string socket;
};
void add_launch_options(CLI::App& app, LaunchTarget& t);

/// The words bash completion offers after `holo VERB [SUB_VERB]`: the sub-verbs and options of
/// `app` (or of its sub-verb `sub_verb` when it has one of that name), one per line, sub-verbs
/// first. parse() prints them and exits 0 when argv[1] is `--complete` (argv[2]: the sub-verb);
/// shared/cli/completion/holo.bash asks each verb so.
std::string completion_words(const CLI::App& app, const std::string& sub_verb);

}  // namespace holo::cli
