// Exhibit YAML -> Exhibit. Every map is read through MapReader, so an unknown or misspelt key is an
// error with file:line:col, and every number is range-checked. yaml-cpp throws on syntax errors;
// they are caught here and returned as located errors (nothing throws across the API).

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "shared/scene/scene.hpp"
#include "shared/scene/yaml_reader.hpp"

namespace holo::scene {
namespace {

using detail::ErrorSink;
using detail::MapReader;

constexpr float kDegToRad = 3.14159265358979323846f / 180.0f;

uint64_t fnv1a_bytes(std::string_view s, uint64_t h) {
    for (char c : s) {
        h ^= static_cast<uint8_t>(c);
        h *= 1099511628211ull;
    }
    return h;
}

// The text the content hash covers: the file without its top-level `calibration:` line(s) (a block
// mapping's top-level key starts in column 0), so referencing or recalibrating the camera poses
// does not invalidate caches of rendered frames.
uint64_t fnv1a_exhibit_text(std::string_view text, uint64_t h) {
    size_t at = 0;
    while (at < text.size()) {
        size_t end = text.find('\n', at);
        end = end == std::string_view::npos ? text.size() : end + 1;
        std::string_view line = text.substr(at, end - at);
        if (line.rfind("calibration:", 0) != 0) h = fnv1a_bytes(line, h);
        at = end;
    }
    return h;
}

struct Ctx {
    ErrorSink sink;
    std::filesystem::path base_dir;
    uint64_t hash = 1469598103934665603ull;
};

Pose read_pose(MapReader& parent, const std::string& key) {
    Pose p;
    YAML::Node n = parent.node(key);
    if (!n) return p;
    MapReader r(n, parent.key_path(key), parent.sink());
    p.position = r.vec3("position", p.position);
    p.rpy_deg = r.vec3("rpy_deg", p.rpy_deg);
    p.scale = static_cast<float>(r.number("scale", 1.0, 1e-6, 1e6));
    r.finish();
    return p;
}

Texture read_texture(MapReader& parent, const std::string& key) {
    Texture t;
    YAML::Node n = parent.node(key);
    if (!n) {
        parent.sink().add(parent.yaml().Mark(), fmt::format("{}: required key missing", parent.key_path(key)));
        return t;
    }
    MapReader r(n, parent.key_path(key), parent.sink());
    std::string type = r.choice("type", "constant", {"constant", "checker", "stripes", "noise", "gradient"});
    if (type == "constant") t.kind = Texture::Kind::kConstant;
    if (type == "checker") t.kind = Texture::Kind::kChecker;
    if (type == "stripes") t.kind = Texture::Kind::kStripes;
    if (type == "noise") t.kind = Texture::Kind::kNoise;
    if (type == "gradient") t.kind = Texture::Kind::kGradient;
    t.color_a = r.vec3("color_a", t.color_a);
    if (type != "constant") {
        t.color_b = r.vec3("color_b", t.color_b);
        t.scale_m = static_cast<float>(r.number("scale_m", t.scale_m, 1e-4, 1e3));
    }
    if (type == "stripes" || type == "gradient") t.axis = r.integer("axis", 0, 0, 2);
    t.intensity = static_cast<float>(r.number("intensity", 1.0, 0.0, 1e4));
    for (float c : {t.color_a.x, t.color_a.y, t.color_a.z, t.color_b.x, t.color_b.y, t.color_b.z}) {
        if (c < 0.0f) {
            parent.sink().add(n.Mark(), fmt::format("{}: colours are radiance and must be >= 0", parent.key_path(key)));
            break;
        }
    }
    r.finish();
    return t;
}

Mesh read_mesh(MapReader& parent, const std::string& key, Ctx& ctx) {
    YAML::Node n = parent.node(key);
    if (!n) {
        parent.sink().add(parent.yaml().Mark(), fmt::format("{}: required key missing", parent.key_path(key)));
        return {};
    }
    MapReader r(n, parent.key_path(key), parent.sink());
    std::string type = r.choice("type", "", {"box", "plane", "sphere", "cylinder", "revolution", "file"});
    Mesh m;
    if (type == "box") {
        m = make_box(r.vec3("size", glm::vec3(1.0f)), r.boolean("inward", false));
    } else if (type == "plane") {
        m = make_plane(r.vec2("size", glm::vec2(1.0f)));
    } else if (type == "sphere") {
        float radius = static_cast<float>(r.number_required("radius", 1e-4, 1e3));
        m = make_sphere(radius, r.integer("segments", 32, 4, 512));
    } else if (type == "cylinder") {
        float radius = static_cast<float>(r.number_required("radius", 1e-4, 1e3));
        float height = static_cast<float>(r.number_required("height", 1e-4, 1e3));
        m = make_cylinder(radius, height, r.integer("segments", 24, 3, 512));
    } else if (type == "revolution") {
        YAML::Node pn = r.node("profile");
        std::vector<glm::vec2> profile;
        if (!pn || !pn.IsSequence() || pn.size() < 2) {
            r.sink().add(pn ? pn.Mark() : n.Mark(),
                         fmt::format("{}: expected a list of at least 2 [radius, z] points", r.key_path("profile")));
        } else {
            for (size_t i = 0; i < pn.size(); ++i) {
                glm::vec2 v(0.0f);
                if (detail::read_numbers(pn[i], 2, &v.x, fmt::format("{}[{}]", r.key_path("profile"), i), r.sink())) {
                    if (v.x < 0.0f)
                        r.sink().add(pn[i].Mark(), fmt::format("{}[{}]: radius must be >= 0, found {}",
                                                               r.key_path("profile"), i, v.x));
                    profile.push_back(v);
                }
            }
        }
        int segments = r.integer("segments", 64, 3, 1024);
        if (profile.size() >= 2) m = make_revolution(profile, segments);
    } else if (type == "file") {
        std::string rel = r.string_required("path");
        if (!rel.empty()) {
            std::filesystem::path p = ctx.base_dir / rel;
            std::ifstream f(p, std::ios::binary);
            std::stringstream ss;
            ss << f.rdbuf();
            ctx.hash = fnv1a_bytes(ss.str(), ctx.hash);
            auto loaded = load_mesh_file(p);
            if (!loaded)
                r.sink().add(r.node("path").Mark(), fmt::format("{}: {}", r.key_path("path"), loaded.error().message));
            else
                m = std::move(loaded.value());
        }
    }
    r.finish();
    return m;
}

Surface read_surface(const YAML::Node& n, const std::string& path, Ctx& ctx) {
    MapReader r(n, path, ctx.sink);
    Surface s;
    s.name = r.string_required("name");
    s.mesh = read_mesh(r, "mesh", ctx);
    s.parent_from_local = read_pose(r, "pose").matrix();
    s.texture = read_texture(r, "texture");
    r.finish();
    return s;
}

std::vector<Surface> read_surfaces(MapReader& parent, const std::string& key, Ctx& ctx, bool required) {
    std::vector<Surface> out;
    YAML::Node n = parent.node(key);
    if (!n) {
        if (required)
            ctx.sink.add(parent.yaml().Mark(), fmt::format("{}: required list missing", parent.key_path(key)));
        return out;
    }
    if (!n.IsSequence()) {
        ctx.sink.add(n.Mark(), fmt::format("{}: expected a list", parent.key_path(key)));
        return out;
    }
    for (size_t i = 0; i < n.size(); ++i)
        out.push_back(read_surface(n[i], fmt::format("{}[{}]", parent.key_path(key), i), ctx));
    return out;
}

void read_object(MapReader& top, Exhibit& ex, Ctx& ctx) {
    YAML::Node n = top.node("virtual_object");
    if (!n) {
        ctx.sink.add(top.yaml().Mark(), "virtual_object: required key missing");
        return;
    }
    MapReader r(n, "virtual_object", ctx.sink);
    ex.object.name = r.string_required("name");
    ex.object.pose = read_pose(r, "pose");
    glm::mat4 world_from_object = ex.object.pose.matrix();
    YAML::Node parts = r.node("parts");
    if (!parts || !parts.IsSequence() || parts.size() == 0) {
        ctx.sink.add(parts ? parts.Mark() : n.Mark(), "virtual_object.parts: expected a non-empty list");
    } else {
        for (size_t i = 0; i < parts.size(); ++i) {
            MapReader pr(parts[i], fmt::format("virtual_object.parts[{}]", i), ctx.sink);
            VirtualPart part;
            part.name = pr.string("name", fmt::format("part{}", i));
            Mesh local = read_mesh(pr, "mesh", ctx);
            glm::mat4 m = world_from_object * read_pose(pr, "pose").matrix();
            part.mesh.append(local, m);
            YAML::Node mat = pr.node("material");
            if (!mat) {
                ctx.sink.add(parts[i].Mark(), fmt::format("virtual_object.parts[{}].material: required key missing", i));
            } else {
                MapReader mr(mat, fmt::format("virtual_object.parts[{}].material", i), ctx.sink);
                part.material.f0 = mr.vec3("f0", part.material.f0);
                part.material.roughness = static_cast<float>(mr.number("roughness", part.material.roughness, 0.0, 1.0));
                for (int c = 0; c < 3; ++c)
                    if (part.material.f0[c] < 0.0f || part.material.f0[c] > 1.0f)
                        ctx.sink.add(mat.Mark(), fmt::format("virtual_object.parts[{}].material.f0: each channel must "
                                                             "be in [0, 1], found {}", i, part.material.f0[c]));
                mr.finish();
            }
            pr.finish();
            ex.object.parts.push_back(std::move(part));
        }
    }
    r.finish();
    bool first = true;
    for (const auto& p : ex.object.parts) {
        glm::vec3 lo, hi;
        if (!p.mesh.bounds(lo, hi)) continue;
        ex.object.bounds_min = first ? lo : glm::min(ex.object.bounds_min, lo);
        ex.object.bounds_max = first ? hi : glm::max(ex.object.bounds_max, hi);
        first = false;
    }
}

void read_actors(MapReader& top, Exhibit& ex, Ctx& ctx) {
    YAML::Node n = top.node("actors");
    if (!n) return;
    if (!n.IsSequence()) {
        ctx.sink.add(n.Mark(), "actors: expected a list");
        return;
    }
    for (size_t i = 0; i < n.size(); ++i) {
        std::string path = fmt::format("actors[{}]", i);
        MapReader r(n[i], path, ctx.sink);
        Actor a;
        a.name = r.string_required("name");
        a.loop = r.boolean("loop", false);
        YAML::Node pn = r.node("path");
        if (!pn || !pn.IsSequence() || pn.size() == 0) {
            ctx.sink.add(pn ? pn.Mark() : n[i].Mark(), path + ".path: expected a non-empty list of keyframes");
        } else {
            for (size_t k = 0; k < pn.size(); ++k) {
                MapReader kr(pn[k], fmt::format("{}.path[{}]", path, k), ctx.sink);
                Keyframe key;
                key.t_s = kr.number_required("t_s", 0.0, 1e6);
                key.position = kr.vec3("position", key.position);
                key.yaw_deg = static_cast<float>(kr.number("yaw_deg", 0.0, -3600.0, 3600.0));
                kr.finish();
                if (!a.path.empty() && key.t_s <= a.path.back().t_s)
                    ctx.sink.add(pn[k].Mark(), fmt::format("{}.path[{}].t_s: keyframe times must increase, found {} "
                                                           "after {}", path, k, key.t_s, a.path.back().t_s));
                a.path.push_back(key);
            }
        }
        a.parts = read_surfaces(r, "parts", ctx, true);
        r.finish();
        ex.actors.push_back(std::move(a));
    }
}

void read_cameras(MapReader& top, Exhibit& ex) {
    YAML::Node n = top.node("cameras");
    if (!n) return;
    MapReader r(n, "cameras", top.sink());
    CameraModel& m = ex.camera_model;
    m.width = static_cast<uint32_t>(r.integer("width", m.width, 16, 4096));
    m.height = static_cast<uint32_t>(r.integer("height", m.height, 16, 4096));
    m.hfov_deg = static_cast<float>(r.number("hfov_deg", m.hfov_deg, 1.0, 170.0));
    m.vfov_deg = static_cast<float>(r.number("vfov_deg", m.vfov_deg, 1.0, 170.0));
    m.min_depth_m = static_cast<float>(r.number("min_depth_m", m.min_depth_m, 0.0, 100.0));
    m.max_depth_m = static_cast<float>(r.number("max_depth_m", m.max_depth_m, 0.01, 1000.0));
    m.rate_hz = r.number("rate_hz", m.rate_hz, 0.1, 1000.0);
    float dist = static_cast<float>(r.number("mount_distance_m", ex.pyramid.base_size_m * 0.5 + 0.01, 0.0, 10.0));
    float height = static_cast<float>(r.number("mount_height_m", -0.06, -10.0, 10.0));
    float pitch = static_cast<float>(r.number("pitch_deg", 0.0, -80.0, 80.0));
    for (int k = 0; k < kSideCount; ++k) {
        float a = k * 90.0f * kDegToRad;
        glm::vec3 out(std::cos(a), std::sin(a), 0.0f);
        ex.cameras[k].position = glm::vec3(dist * out.x, dist * out.y, height);
        ex.cameras[k].target = ex.cameras[k].position + out + glm::vec3(0, 0, std::tan(pitch * kDegToRad));
    }
    YAML::Node poses = r.node("poses");
    if (poses) {
        if (!poses.IsSequence() || poses.size() != kSideCount) {
            r.sink().add(poses.Mark(), "cameras.poses: expected a list of 4 {position, target}, one per side");
        } else {
            for (int k = 0; k < kSideCount; ++k) {
                MapReader pr(poses[k], fmt::format("cameras.poses[{}]", k), r.sink());
                ex.cameras[k].position = pr.vec3("position", ex.cameras[k].position);
                ex.cameras[k].target = pr.vec3("target", ex.cameras[k].target);
                pr.finish();
            }
        }
    }
    if (m.min_depth_m >= m.max_depth_m)
        r.sink().add(n.Mark(), fmt::format("cameras: min_depth_m {} must be below max_depth_m {}", m.min_depth_m,
                                           m.max_depth_m));
    r.finish();
}

void read_views(MapReader& top, Exhibit& ex) {
    ViewSpec& v = ex.views;
    v.target = ex.object.center();
    float dist = 0.85f, height = 0.3f;
    YAML::Node n = top.node("views");
    std::optional<MapReader> r;
    if (n) {
        r.emplace(n, "views", top.sink());
        v.width = static_cast<uint32_t>(r->integer("width", v.width, 8, 8192));
        v.height = static_cast<uint32_t>(r->integer("height", v.height, 8, 8192));
        v.fov_deg = static_cast<float>(r->number("fov_deg", v.fov_deg, 1.0, 170.0));
        v.target = r->vec3("target", v.target);
        dist = static_cast<float>(r->number("distance_m", dist, 0.01, 100.0));
        height = static_cast<float>(r->number("height_m", height, -100.0, 100.0));
    }
    for (int k = 0; k < kSideCount; ++k) {
        float a = k * 90.0f * kDegToRad;
        v.eyes[k] = glm::vec3(dist * std::cos(a), dist * std::sin(a), height);
    }
    if (r) {
        YAML::Node eyes = r->node("eyes");
        if (eyes) {
            if (!eyes.IsSequence() || eyes.size() != kSideCount) {
                r->sink().add(eyes.Mark(), "views.eyes: expected a list of 4 [x, y, z], one per side");
            } else {
                for (int k = 0; k < kSideCount; ++k)
                    detail::read_numbers(eyes[k], 3, &v.eyes[k].x, fmt::format("views.eyes[{}]", k), r->sink());
            }
        }
        r->finish();
    }
}

std::string found_text(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
}

/// A required number in the half-open range (0, hi] (MapReader's ranges are closed).
float read_positive(MapReader& r, const std::string& key, double hi) {
    YAML::Node n = r.node(key);
    const std::string allowed = fmt::format("a number in (0, {}]", hi);
    if (!n) {
        r.sink().add(r.yaml().Mark(), fmt::format("{}: required key missing (allowed: {})", r.key_path(key), allowed));
        return 1.0f;
    }
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v) || v <= 0.0 || v > hi) {
        r.sink().add(n.Mark(), fmt::format("{}: out of range (allowed: {}, found: {})", r.key_path(key), allowed,
                                           found_text(n)));
        return 1.0f;
    }
    return static_cast<float>(v);
}

std::vector<int> read_camera_indices(MapReader& r, const std::string& key) {
    std::vector<int> out;
    YAML::Node n = r.node(key);
    if (!n) return out;
    const std::string path = r.key_path(key);
    if (!n.IsSequence() || n.size() == 0) {
        r.sink().add(n.Mark(), fmt::format("{}: expected a non-empty list of camera indices (allowed: 0, 1, 2, 3; "
                                           "leave the key out for every camera), found: {}",
                                           path, n.IsSequence() ? "an empty list" : found_text(n)));
        return out;
    }
    for (size_t i = 0; i < n.size(); ++i) {
        int c = -1;
        if (!n[i].IsScalar() || !YAML::convert<int>::decode(n[i], c) || c < 0 || c >= kSideCount) {
            r.sink().add(n[i].Mark(), fmt::format("{}[{}]: not a camera index (allowed: 0, 1, 2, 3, found: {})", path,
                                                  i, found_text(n[i])));
            continue;
        }
        if (std::find(out.begin(), out.end(), c) != out.end())
            r.sink().add(n[i].Mark(), fmt::format("{}[{}]: camera {} is listed twice", path, i, c));
        out.push_back(c);
    }
    return out;
}

/// A camera that `step` and an earlier step at the same at_s both apply to, else -1.
int shared_camera_at_same_time(const std::vector<ExposureStep>& earlier, const ExposureStep& step) {
    for (auto it = earlier.rbegin(); it != earlier.rend() && it->at_s == step.at_s; ++it)
        for (int c = 0; c < kSideCount; ++c)
            if (it->applies_to(c) && step.applies_to(c)) return c;
    return -1;
}

/// sensor.exposure_steps: [{at_s, gain, cameras}], sorted by at_s; two steps at one time must not
/// share a camera (which one would win is not obvious from the file).
std::vector<ExposureStep> read_exposure_steps(MapReader& sensor) {
    std::vector<ExposureStep> out;
    YAML::Node n = sensor.node("exposure_steps");
    if (!n) return out;
    const std::string path = sensor.key_path("exposure_steps");
    if (!n.IsSequence()) {
        sensor.sink().add(n.Mark(), fmt::format("{}: expected a list of {{at_s, gain, cameras}} (found: {})", path,
                                                found_text(n)));
        return out;
    }
    for (size_t i = 0; i < n.size(); ++i) {
        MapReader r(n[i], fmt::format("{}[{}]", path, i), sensor.sink());
        ExposureStep step;
        step.at_s = r.number_required("at_s", 0.0, 3600.0);
        step.gain = read_positive(r, "gain", 16.0);
        step.cameras = read_camera_indices(r, "cameras");
        r.finish();
        if (!out.empty() && r.yaml().IsMap() && r.yaml()["at_s"]) {
            const ExposureStep& prev = out.back();
            if (step.at_s < prev.at_s) {
                sensor.sink().add(r.yaml()["at_s"].Mark(),
                                  fmt::format("{}[{}].at_s: steps must be sorted by at_s (allowed: >= {}, found: {})",
                                              path, i, prev.at_s, step.at_s));
            } else if (int c = shared_camera_at_same_time(out, step); c >= 0) {
                sensor.sink().add(r.yaml()["at_s"].Mark(),
                                  fmt::format("{}[{}].at_s: a second step for camera {} at {} s (allowed: one step "
                                              "per camera and time, found: two)", path, i, c, step.at_s));
            }
        }
        out.push_back(std::move(step));
    }
    return out;
}

void read_sensor(MapReader& top, Exhibit& ex) {
    YAML::Node n = top.node("sensor");
    if (!n) return;
    MapReader r(n, "sensor", top.sink());
    SensorModel& s = ex.sensor;
    s.enabled = r.boolean("enabled", s.enabled);
    s.seed = static_cast<uint64_t>(r.number("seed", static_cast<double>(s.seed), 0.0, 4294967295.0));
    s.depth_noise = r.boolean("depth_noise", s.depth_noise);
    s.baseline_m = static_cast<float>(r.number("baseline_m", s.baseline_m, 0.001, 10.0));
    s.disparity_sigma_px = static_cast<float>(r.number("disparity_sigma_px", s.disparity_sigma_px, 0.0, 10.0));
    s.edge_holes = r.boolean("edge_holes", s.edge_holes);
    s.edge_jump_m = static_cast<float>(r.number("edge_jump_m", s.edge_jump_m, 0.001, 100.0));
    s.edge_width_px = r.integer("edge_width_px", s.edge_width_px, 0, 32);
    s.textureless_holes = r.boolean("textureless_holes", s.textureless_holes);
    s.textureless_contrast = static_cast<float>(r.number("textureless_contrast", s.textureless_contrast, 0.0, 1.0));
    s.textureless_window_px = r.integer("textureless_window_px", s.textureless_window_px, 3, 63);
    s.textureless_drop = static_cast<float>(r.number("textureless_drop", s.textureless_drop, 0.0, 1.0));
    s.flying_pixels = r.boolean("flying_pixels", s.flying_pixels);
    s.flying_probability = static_cast<float>(r.number("flying_probability", s.flying_probability, 0.0, 1.0));
    s.flicker = r.boolean("flicker", s.flicker);
    s.flicker_dropout = static_cast<float>(r.number("flicker_dropout", s.flicker_dropout, 0.0, 1.0));
    s.color_noise = r.boolean("color_noise", s.color_noise);
    s.color_sigma = static_cast<float>(r.number("color_sigma", s.color_sigma, 0.0, 1.0));
    s.exposure_steps = read_exposure_steps(r);
    r.finish();
}

/// lighting_steps: [{at_s, scale, objects: [names]}] after the background is read (names are
/// checked against it), sorted by at_s, no two steps at one time naming one surface.
void read_lighting_steps(MapReader& top, Exhibit& ex) {
    YAML::Node n = top.node("lighting_steps");
    if (!n) return;
    if (!n.IsSequence()) {
        top.sink().add(n.Mark(), fmt::format("lighting_steps: expected a list of {{at_s, scale, objects}} (found: {})",
                                             found_text(n)));
        return;
    }
    std::vector<std::string> names;
    for (const Surface& s : ex.background)
        if (std::find(names.begin(), names.end(), s.name) == names.end()) names.push_back(s.name);
    for (size_t i = 0; i < n.size(); ++i) {
        const std::string path = fmt::format("lighting_steps[{}]", i);
        MapReader r(n[i], path, top.sink());
        LightingStep step;
        step.at_s = r.number_required("at_s", 0.0, 3600.0);
        step.scale = static_cast<float>(r.number_required("scale", 0.0, 100.0));
        YAML::Node on = r.node("objects");
        r.finish();  // a misspelt `objects` is reported as the unknown key it is
        if (!on || !on.IsSequence() || on.size() == 0) {
            top.sink().add(on ? on.Mark() : n[i].Mark(),
                           fmt::format("{}.objects: expected a non-empty list of background surface names (allowed: "
                                       "{}), found: {}", path, fmt::join(names, ", "),
                                       !on ? "nothing" : on.IsSequence() ? "an empty list" : found_text(on)));
        } else {
            for (size_t k = 0; k < on.size(); ++k) {
                const std::string name = on[k].IsScalar() ? on[k].Scalar() : std::string();
                if (std::find(names.begin(), names.end(), name) == names.end() || !on[k].IsScalar()) {
                    top.sink().add(on[k].Mark(), fmt::format("{}.objects[{}]: not a background surface (allowed: {}, "
                                                             "found: {})", path, k, fmt::join(names, ", "),
                                                             found_text(on[k])));
                    continue;
                }
                if (std::find(step.objects.begin(), step.objects.end(), name) != step.objects.end())
                    top.sink().add(on[k].Mark(), fmt::format("{}.objects[{}]: '{}' is listed twice", path, k, name));
                step.objects.push_back(name);
                for (size_t b = 0; b < ex.background.size(); ++b)
                    if (ex.background[b].name == name) step.surfaces.push_back(static_cast<int>(b));
            }
        }
        if (!ex.lighting_steps.empty() && n[i].IsMap() && n[i]["at_s"]) {
            const LightingStep& prev = ex.lighting_steps.back();
            if (step.at_s < prev.at_s) {
                top.sink().add(n[i]["at_s"].Mark(), fmt::format("{}.at_s: steps must be sorted by at_s (allowed: >= "
                                                                "{}, found: {})", path, prev.at_s, step.at_s));
            } else {
                for (auto it = ex.lighting_steps.rbegin(); it != ex.lighting_steps.rend() && it->at_s == step.at_s; ++it)
                    for (const std::string& o : step.objects)
                        if (std::find(it->objects.begin(), it->objects.end(), o) != it->objects.end())
                            top.sink().add(n[i]["at_s"].Mark(),
                                           fmt::format("{}.at_s: a second step for '{}' at {} s (allowed: one step per "
                                                       "surface and time, found: two)", path, o, step.at_s));
            }
        }
        ex.lighting_steps.push_back(std::move(step));
    }
}

void read_exhibit(const YAML::Node& root, Exhibit& ex, Ctx& ctx) {
    MapReader top(root, "", ctx.sink);
    if (ctx.sink.failed()) return;
    ex.name = top.string_required("name");
    if (YAML::Node n = top.node("timeline")) {
        MapReader r(n, "timeline", ctx.sink);
        ex.timeline.duration_s = r.number("duration_s", ex.timeline.duration_s, 0.0, 3600.0);
        ex.timeline.frame_rate_hz = r.number("frame_rate_hz", ex.timeline.frame_rate_hz, 0.1, 1000.0);
        r.finish();
    }
    if (YAML::Node n = top.node("pyramid")) {
        MapReader r(n, "pyramid", ctx.sink);
        ex.pyramid.base_size_m = static_cast<float>(r.number("base_size_m", ex.pyramid.base_size_m, 0.01, 10.0));
        ex.pyramid.base_height_m = static_cast<float>(r.number("base_height_m", ex.pyramid.base_height_m, 0.01, 10.0));
        ex.pyramid.glass_height_m = static_cast<float>(r.number("glass_height_m", ex.pyramid.glass_height_m, 0.0, 10.0));
        if (r.has("base_texture")) ex.pyramid.base_texture = read_texture(r, "base_texture");
        r.finish();
    }
    read_object(top, ex, ctx);
    read_cameras(top, ex);
    if (YAML::Node n = top.node("panorama")) {
        MapReader r(n, "panorama", ctx.sink);
        ex.panorama.position = r.vec3("position", ex.panorama.position);
        ex.panorama.width = static_cast<uint32_t>(r.integer("width", ex.panorama.width, 8, 16384));
        ex.panorama.height = static_cast<uint32_t>(r.integer("height", ex.panorama.height, 4, 8192));
        r.finish();
    }
    read_views(top, ex);
    read_sensor(top, ex);
    if (top.has("calibration")) {
        const std::string rel = top.string_required("calibration");
        if (!rel.empty()) ex.calibration = (ctx.base_dir / rel).lexically_normal();
    }
    Surface base;
    base.name = "pyramid_base";
    base.mesh = make_box({ex.pyramid.base_size_m, ex.pyramid.base_size_m, ex.pyramid.base_height_m});
    base.parent_from_local = Pose{{0.0f, 0.0f, -0.5f * ex.pyramid.base_height_m}}.matrix();
    base.texture = ex.pyramid.base_texture;
    ex.background.push_back(std::move(base));
    for (auto& s : read_surfaces(top, "background", ctx, true)) ex.background.push_back(std::move(s));
    read_lighting_steps(top, ex);
    read_actors(top, ex, ctx);
    top.finish();
}

}  // namespace

Result<Exhibit> parse_exhibit(std::string_view text, const std::string& source_name,
                              const std::filesystem::path& base_dir) {
    Ctx ctx;
    ctx.sink.source = source_name;
    ctx.base_dir = base_dir;
    ctx.hash = fnv1a_exhibit_text(text, fnv1a_bytes(fmt::format("holo-render-v{}", kRenderVersion), ctx.hash));
    Exhibit ex;
    ex.source = source_name;
    try {
        YAML::Node root = YAML::Load(std::string(text));
        read_exhibit(root, ex, ctx);
    } catch (const YAML::Exception& e) {
        ctx.sink.add(e.mark, e.msg);
    }
    if (ctx.sink.failed()) return Error{*ctx.sink.first};
    ex.content_hash = fmt::format("{:016x}", ctx.hash);
    return ex;
}

Result<Exhibit> load_exhibit(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return make_error("{}: cannot open exhibit file", path.string());
    std::stringstream ss;
    ss << f.rdbuf();
    return parse_exhibit(ss.str(), path.string(), path.parent_path());
}

}  // namespace holo::scene
