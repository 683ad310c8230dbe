#include "shared/zed2/calibration.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/stat.h>

namespace holo::zed2 {

namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
}

struct Entry {
    std::string value;
    int line;
};
using Ini = std::map<std::string, std::map<std::string, Entry>>;  // lower-case section -> key

Result<Ini> parse_ini(std::string_view text, std::string_view source) {
    Ini ini;
    std::string section;
    int line_no = 0;
    size_t at = 0;
    while (at <= text.size()) {
        size_t end = text.find('\n', at);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = trim(text.substr(at, end - at));
        at = end + 1;
        ++line_no;
        if (line.empty() || line[0] == '#' || line[0] == ';') continue;
        if (line.front() == '[') {
            if (line.back() != ']')
                return make_error("{}:{}: section header '{}' has no closing ']'", source, line_no, line);
            section = lower(trim(line.substr(1, line.size() - 2)));
            ini[section];
            continue;
        }
        size_t eq = line.find('=');
        if (eq == std::string_view::npos)
            return make_error("{}:{}: expected 'key=value' or '[SECTION]', found '{}'", source, line_no, line);
        if (section.empty())
            return make_error("{}:{}: key '{}' before any [SECTION]", source, line_no, trim(line.substr(0, eq)));
        ini[section][lower(trim(line.substr(0, eq)))] = Entry{std::string(trim(line.substr(eq + 1))), line_no};
    }
    return ini;
}

// One lookup that turns a missing section, a missing key or a bad number into an error naming it.
class Reader {
public:
    Reader(const Ini& ini, std::string_view source) : ini_(ini), source_(source) {}

    Result<double> number(std::string_view section, std::string_view key) const {
        auto s = ini_.find(lower(section));
        if (s == ini_.end())
            return make_error("{}: missing section [{}] (a ZED SN<serial>.conf has [LEFT_CAM_<RES>], "
                              "[RIGHT_CAM_<RES>] and [STEREO])", source_, section);
        auto k = s->second.find(lower(key));
        if (k == s->second.end())
            return make_error("{}: section [{}] has no key '{}'", source_, section, key);
        const std::string& v = k->second.value;
        // strtod honours the locale; the file always uses '.', so parse with from_chars.
        double out = 0;
        auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
        if (ec != std::errc() || ptr != v.data() + v.size())
            return make_error("{}:{}: [{}] {} = '{}' is not a number", source_, k->second.line, section,
                              key, v);
        return out;
    }
    bool has(std::string_view section, std::string_view key) const {
        auto s = ini_.find(lower(section));
        return s != ini_.end() && s->second.count(lower(key)) > 0;
    }

private:
    const Ini& ini_;
    std::string_view source_;
};

Result<EyeIntrinsics> read_eye(const Reader& r, const std::string& section) {
    EyeIntrinsics e;
    double* fields[] = {&e.fx, &e.fy, &e.cx, &e.cy, &e.distortion[0], &e.distortion[1],
                        &e.distortion[2], &e.distortion[3], &e.distortion[4]};
    const char* names[] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
    for (int i = 0; i < 9; ++i) {
        // k3 is absent from some older files; it is then zero.
        if (i == 8 && !r.has(section, names[i])) continue;
        auto v = r.number(section, names[i]);
        if (!v) return v.error();
        *fields[i] = *v;
    }
    if (e.fx <= 0 || e.fy <= 0)
        return make_error("[{}]: fx = {}, fy = {}: focal lengths must be > 0", section, e.fx, e.fy);
    return e;
}

}  // namespace

std::array<int, 2> eye_size(Resolution r) {
    switch (r) {
        case Resolution::k2K: return {2208, 1242};
        case Resolution::kFHD: return {1920, 1080};
        case Resolution::kHD: return {1280, 720};
        case Resolution::kVGA: return {672, 376};
    }
    return {0, 0};
}

std::vector<int> frame_rates(Resolution r) {
    switch (r) {
        case Resolution::k2K: return {15};
        case Resolution::kFHD: return {15, 30};
        case Resolution::kHD: return {15, 30, 60};
        case Resolution::kVGA: return {15, 30, 60, 100};
    }
    return {};
}

std::string_view resolution_name(Resolution r) {
    switch (r) {
        case Resolution::k2K: return "2K";
        case Resolution::kFHD: return "FHD";
        case Resolution::kHD: return "HD";
        case Resolution::kVGA: return "VGA";
    }
    return "?";
}

Result<Resolution> parse_resolution(std::string_view s) {
    std::string l = lower(s);
    if (l == "2k") return Resolution::k2K;
    if (l == "fhd") return Resolution::kFHD;
    if (l == "hd") return Resolution::kHD;
    if (l == "vga") return Resolution::kVGA;
    return make_error("resolution '{}': allowed values are 2k, fhd, hd, vga", s);
}

Result<StereoCalibration> parse_calibration(std::string_view text, Resolution res,
                                            std::string_view source) {
    auto ini = parse_ini(text, source);
    if (!ini) return ini.error();
    Reader r(*ini, source);
    const std::string suffix(resolution_name(res));
    StereoCalibration c;
    c.resolution = res;
    auto [w, h] = eye_size(res);
    c.width = w;
    c.height = h;
    auto left = read_eye(r, "LEFT_CAM_" + suffix);
    if (!left) return left.error();
    auto right = read_eye(r, "RIGHT_CAM_" + suffix);
    if (!right) return right.error();
    c.left = *left;
    c.right = *right;
    auto baseline = r.number("STEREO", "Baseline");
    if (!baseline) return baseline.error();
    if (*baseline <= 0) return make_error("{}: [STEREO] Baseline = {} mm must be > 0", source, *baseline);
    c.baseline_m = *baseline * 1e-3;
    // Translations exist per resolution in newer files (TY_HD) and once in older ones (TY).
    for (auto [key, out] : {std::pair{"TY", &c.ty_m}, std::pair{"TZ", &c.tz_m}}) {
        std::string k = std::string(key) + "_" + suffix;
        if (!r.has("STEREO", k)) k = key;
        if (!r.has("STEREO", k)) continue;
        auto v = r.number("STEREO", k);
        if (!v) return v.error();
        *out = *v * 1e-3;
    }
    const char* rot[] = {"RX_", "CV_", "RZ_"};
    for (int i = 0; i < 3; ++i) {
        auto v = r.number("STEREO", rot[i] + suffix);
        if (!v) return v.error();
        c.rotation_rodrigues[i] = *v;
    }
    return c;
}

Result<StereoCalibration> load_calibration(const std::string& path, Resolution res) {
    std::ifstream in(path);
    if (!in)
        return make_error("cannot read ZED calibration file {}: {}", path, std::strerror(errno));
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_calibration(ss.str(), res, path);
}

Result<std::string> find_calibration_file(std::string_view serial,
                                          const std::vector<std::string>& directories) {
    std::string name = fmt::format("SN{}.conf", serial);
    std::string tried;
    for (const auto& d : directories) {
        std::string p = d.empty() ? name : (d.back() == '/' ? d + name : d + "/" + name);
        struct stat st {};
        if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return p;
        tried += (tried.empty() ? "" : ", ") + p;
    }
    return make_error("no calibration file for ZED serial {}: tried {}; download it from "
                      "calib.stereolabs.com/?SN={} and put it in one of those directories "
                      "(or set $HOLO_ZED_SETTINGS)", serial, tried.empty() ? "(no directories)" : tried, serial);
}

std::vector<std::string> default_calibration_dirs() {
    std::vector<std::string> dirs;
    if (const char* e = std::getenv("HOLO_ZED_SETTINGS"); e && *e) dirs.emplace_back(e);
    dirs.emplace_back("/usr/local/zed/settings");
    if (const char* home = std::getenv("HOME"); home && *home)
        dirs.emplace_back(std::string(home) + "/.config/holo/zed");
    return dirs;
}

StereoCalibration ideal_calibration(Resolution res, int w, int h, double f, double baseline_m) {
    StereoCalibration c;
    c.resolution = res;
    c.width = w;
    c.height = h;
    c.left = c.right = EyeIntrinsics{f, f, (w - 1) / 2.0, (h - 1) / 2.0, {}};
    c.baseline_m = baseline_m;
    return c;
}

}  // namespace holo::zed2
