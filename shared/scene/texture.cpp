#include "shared/scene/texture.hpp"

#include <algorithm>
#include <cmath>

namespace holo::scene {
namespace {

uint32_t hash3(int x, int y, int z, uint32_t seed) {
    uint32_t h = seed * 0x9E3779B9u;
    h ^= static_cast<uint32_t>(x) * 0x85EBCA6Bu;
    h = (h ^ (h >> 13)) * 0xC2B2AE35u;
    h ^= static_cast<uint32_t>(y) * 0x27D4EB2Fu;
    h = (h ^ (h >> 15)) * 0x165667B1u;
    h ^= static_cast<uint32_t>(z) * 0x9E3779B1u;
    h = (h ^ (h >> 16)) * 0x85EBCA77u;
    return h ^ (h >> 13);
}

float lattice(int x, int y, int z, uint32_t seed) { return (hash3(x, y, z, seed) & 0xFFFFFF) / float(0xFFFFFF); }

float smooth(float t) { return t * t * (3.0f - 2.0f * t); }

}  // namespace

float value_noise(const glm::vec3& p, uint32_t seed) {
    glm::vec3 f = glm::floor(p);
    glm::ivec3 i(f);
    glm::vec3 t = p - f;
    glm::vec3 s(smooth(t.x), smooth(t.y), smooth(t.z));
    float c[2][2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) c[dz][dy][dx] = lattice(i.x + dx, i.y + dy, i.z + dz, seed);
    auto lerp = [](float a, float b, float w) { return a + (b - a) * w; };
    float x00 = lerp(c[0][0][0], c[0][0][1], s.x), x01 = lerp(c[0][1][0], c[0][1][1], s.x);
    float x10 = lerp(c[1][0][0], c[1][0][1], s.x), x11 = lerp(c[1][1][0], c[1][1][1], s.x);
    return lerp(lerp(x00, x01, s.y), lerp(x10, x11, s.y), s.z);
}

glm::vec3 Texture::eval(const glm::vec3& p) const {
    float inv = 1.0f / std::max(scale_m, 1e-6f);
    float w = 0.0f;
    switch (kind) {
        case Kind::kConstant: w = 0.0f; break;
        case Kind::kChecker: {
            // The small offset keeps faces lying exactly on a cell boundary (a box's side at x = 0.5
            // cells) from flickering between colours.
            glm::vec3 q = glm::floor(p * inv + 1e-3f);
            int s = static_cast<int>(q.x) + static_cast<int>(q.y) + static_cast<int>(q.z);
            w = (s & 1) ? 1.0f : 0.0f;
            break;
        }
        case Kind::kStripes: {
            float c = p[std::clamp(axis, 0, 2)] * inv + 1e-3f;
            w = (static_cast<int>(std::floor(c)) & 1) ? 1.0f : 0.0f;
            break;
        }
        case Kind::kNoise: {
            float amp = 0.5f, total = 0.0f;
            glm::vec3 q = p * inv;
            for (int o = 0; o < 4; ++o) {
                w += amp * value_noise(q, static_cast<uint32_t>(o));
                total += amp;
                amp *= 0.5f;
                q *= 2.03f;
            }
            w /= total;
            w = std::clamp((w - 0.5f) * 2.0f + 0.5f, 0.0f, 1.0f);  // stretch the contrast
            break;
        }
        case Kind::kGradient: w = std::clamp(0.5f + 0.5f * p[std::clamp(axis, 0, 2)] * inv, 0.0f, 1.0f); break;
    }
    return intensity * (color_a + (color_b - color_a) * w);
}

}  // namespace holo::scene
