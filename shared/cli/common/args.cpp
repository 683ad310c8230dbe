#include "shared/cli/common/args.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace holo::cli {

namespace {

/// The help layout: "usage:" (check_help.cmake and the verbs' docs look for it) and a column
/// wide enough for "--socket PATH".
void format(CLI::App& app) {
    auto f = std::make_shared<CLI::Formatter>();
    f->label("Usage", "usage");
    f->column_width(30);
    app.formatter(f);
}

std::optional<double> number(const std::string& text) {
    if (text.empty()) return std::nullopt;
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(x))
        return std::nullopt;
    return x;
}

std::string found(const std::string& what, const std::string& text) {
    return "expected " + what + ", found '" + text + "'";
}

/// "holo node" for the App named so, "holo node restart" for its sub-verb.
std::string full_name(const CLI::App* app) {
    std::string name = app->get_name();
    for (const CLI::App* p = app->get_parent(); p; p = p->get_parent())
        name = p->get_name() + " " + name;
    return name;
}

/// `text` ending in a newline (CLI11 ends the help with the footer as given).
std::string ended(std::string text) {
    if (!text.empty() && text.back() != '\n') text += '\n';
    return text;
}

}  // namespace

void configure(CLI::App& app) {
    format(app);
    app.fallthrough();
    // An option given twice takes its last value, as the hand-written parsers did (a test
    // harness's --socket after a default one); list options keep every value.
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

CLI::App* add_verb(CLI::App& app, const std::string& name, const std::string& what) {
    CLI::App* sub = app.add_subcommand(name, what);
    format(*sub);
    // The verb's own options are taken after the sub-verb too: the sub-verb's help lists them.
    sub->footer([parent = &app]() {
        std::string out;
        const auto f = std::dynamic_pointer_cast<CLI::Formatter>(parent->get_formatter());
        for (const CLI::Option* o : parent->get_options())
            if (f && o != parent->get_help_ptr()) out += f->make_option(o, false);
        return out.empty() ? out : "Options of " + full_name(parent) + ", taken here too:\n" + out;
    });
    sub->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    sub->fallthrough();
    return sub;
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
    if (argc >= 2 && std::string(argv[1]) == "--complete") {
        std::fputs(completion_words(app, argc >= 3 ? argv[2] : "").c_str(), stdout);
        return 0;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << ended(app.help());
        return 0;
    } catch (const CLI::CallForAllHelp&) {
        std::cout << ended(app.help("", CLI::AppFormatMode::All));
        return 0;
    } catch (const CLI::ParseError& e) {
        // The deepest sub-verb that was named, for the message and the pointer to its help.
        const CLI::App* at = &app;
        for (auto subs = at->get_subcommands(); !subs.empty(); subs = at->get_subcommands())
            at = subs.front();
        const std::string name = full_name(at);
        std::string verbs;  // a verb that needs a sub-verb names them
        for (const CLI::App* s : at->get_subcommands([](const CLI::App*) { return true; }))
            verbs += (verbs.empty() ? "; verbs: " : ", ") + s->get_name();
        std::string what = e.what();
        // A word where the sub-verb belongs: CLI11 says only that one is required.
        if (!verbs.empty() && at->get_subcommands().empty())
            for (const auto& w : at->remaining())
                if (!w.empty() && w[0] != '-') {
                    what = "unknown verb '" + w + "'";
                    break;
                }
        std::fprintf(stderr, "%s: %s%s\nrun '%s --help' for the usage\n", name.c_str(),
                     what.c_str(), verbs.c_str(), name.c_str());
        return kExitUsage;
    }
    return std::nullopt;
}

// Durations and timeouts become steady_clock deadlines (int64 nanoseconds): beyond about 292
// years they overflow, so a duration is at most 10^7 s (116 days).
constexpr double kMaxSeconds = 1e7;
constexpr const char* kMaxSecondsText = "a number of seconds up to 10000000";

CLI::Validator positive_seconds() {
    return CLI::Validator(
        [](std::string& s) {
            auto x = number(s);
            if (x && *x > kMaxSeconds) return found(kMaxSecondsText, s);
            return x && *x > 0 ? std::string() : found("a number of seconds above 0", s);
        },
        "SECONDS>0", "positive_seconds");
}

CLI::Validator nonnegative_seconds() {
    return CLI::Validator(
        [](std::string& s) {
            auto x = number(s);
            if (x && *x > kMaxSeconds) return found(kMaxSecondsText, s);
            return x && *x >= 0 ? std::string() : found("a non-negative number of seconds", s);
        },
        "SECONDS>=0", "nonnegative_seconds");
}

CLI::Validator positive_count() {
    return CLI::Validator(
        [](std::string& s) {
            auto x = number(s);
            return x && *x > 0 && *x == std::floor(*x) && *x < 9.0e18
                       ? std::string()
                       : found("a whole number above 0", s);
        },
        "N>0", "positive_count");
}

CLI::Validator positive_number() {
    return CLI::Validator(
        [](std::string& s) {
            auto x = number(s);
            return x && *x > 0 ? std::string() : found("a number above 0", s);
        },
        "X>0", "positive_number");
}

CLI::Validator whole_number(long long min, long long max) {
    const std::string range = max == LLONG_MAX
                                  ? ">= " + std::to_string(min)
                                  : "from " + std::to_string(min) + " to " + std::to_string(max);
    return CLI::Validator(
        [min, max, range](std::string& s) {
            errno = 0;
            char* end = nullptr;
            const long long x = std::strtoll(s.c_str(), &end, 10);
            const bool ok = !s.empty() && end != s.c_str() && *end == '\0' && errno != ERANGE &&
                            x >= min && x <= max;
            return ok ? std::string() : found("a whole number " + range, s);
        },
        max == LLONG_MAX ? "N>=" + std::to_string(min)
                         : "N in " + std::to_string(min) + ".." + std::to_string(max),
        "whole_number");
}

CLI::Validator assignment() {
    return CLI::Validator(
        [](std::string& s) {
            const size_t at = s.find(":=");
            return at != std::string::npos && at > 0 ? std::string() : found("key:=value", s);
        },
        "KEY:=VALUE", "assignment");
}

void add_launch_options(CLI::App& app, LaunchTarget& t) {
    app.add_option("--launch", t.launch_name,
                   "the running launch of this name (default: the only one running)")
        ->type_name("NAME");
    app.add_option("--socket", t.socket, "the launch's control socket (instead of --launch)")
        ->type_name("PATH");
}

std::string completion_words(const CLI::App& app, const std::string& sub_verb) {
    const CLI::App* at = &app;
    if (!sub_verb.empty()) {
        for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
            if (s->get_name() == sub_verb) at = s;
    }
    std::string out;
    for (const CLI::App* s : at->get_subcommands([](const CLI::App*) { return true; }))
        out += s->get_name() + "\n";
    // The sub-verb's own options, then the verb's (which it takes too), each once.
    std::vector<std::string> seen;
    for (const CLI::App* a = at; a; a = a == &app ? nullptr : &app)
        for (const CLI::Option* o : a->get_options())
            for (const auto& n : o->get_lnames())
                if (std::find(seen.begin(), seen.end(), n) == seen.end()) {
                    seen.push_back(n);
                    out += "--" + n + "\n";
                }
    return out;
}

}  // namespace holo::cli
