#include "shared/synth/raw_frame.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "shared/core/atomic_file.hpp"
#include "shared/core/fd_io.hpp"
#include "shared/synth/synthetic_camera.hpp"

namespace holo::synth {

namespace {

constexpr char kMagic[8] = {'H', 'O', 'L', 'O', 'R', 'G', 'B', 'D'};
// Bump on any change to RawHeader or the plane layout after it.
constexpr uint32_t kRawVersion = 1;

struct SourceStamp {
    int64_t size = -1;
    int64_t mtime_ns = -1;
    bool operator==(const SourceStamp&) const = default;
};

struct RawHeader {
    char magic[8];
    uint32_t version;
    uint32_t width, height;
    uint32_t reserved;
    SourceStamp png, exr;
};
static_assert(sizeof(RawHeader) == 56);

bool stamp_of(const std::filesystem::path& p, SourceStamp& out) {
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0) return false;
    out.size = int64_t(st.st_size);
    out.mtime_ns = int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    return true;
}

size_t payload_bytes(uint32_t w, uint32_t h) { return size_t(w) * h * 3 + size_t(w) * h * 4; }

// Closes a descriptor however the function returns.
struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

}  // namespace

std::filesystem::path cache_raw_path(const std::filesystem::path& dir, int camera, int64_t index) {
    // Same index naming as the PNG: "color_00012.png" -> "rgbd_00012.raw".
    std::string name = cache_color_path(dir, camera, index).stem().string();
    return dir / fmt::format("cam{}", camera) / ("rgbd_" + name.substr(name.find('_') + 1) + ".raw");
}

Result<void> write_raw_frame(const std::filesystem::path& dir, int camera, int64_t index, const cv::Mat& rgb8,
                             const cv::Mat& depth) {
    const auto path = cache_raw_path(dir, camera, index);
    if (rgb8.type() != CV_8UC3 || depth.type() != CV_32FC1 || rgb8.size() != depth.size() || rgb8.empty())
        return make_error("{}: a raw frame needs CV_8UC3 colour and CV_32FC1 depth of one size", path.string());
    RawHeader h{};
    std::memcpy(h.magic, kMagic, sizeof(kMagic));
    h.version = kRawVersion;
    h.width = uint32_t(rgb8.cols);
    h.height = uint32_t(rgb8.rows);
    if (!stamp_of(cache_color_path(dir, camera, index), h.png) || !stamp_of(cache_depth_path(dir, camera, index), h.exr))
        return make_error("{}: its PNG or EXR is missing", path.string());
    const auto tmp = files::temp_path_for(path).string();
    bool good = false;
    {
        Fd f{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
        if (f.fd < 0) return make_error("{}: cannot create: {}", tmp, std::strerror(errno));
        good = fdio::write_all(f.fd, &h, sizeof(h));
        for (int v = 0; good && v < rgb8.rows; ++v) good = fdio::write_all(f.fd, rgb8.ptr(v), size_t(rgb8.cols) * 3);
        for (int v = 0; good && v < depth.rows; ++v) good = fdio::write_all(f.fd, depth.ptr(v), size_t(depth.cols) * 4);
        if (!good) {
            const int e = errno;
            ::unlink(tmp.c_str());
            return make_error("{}: cannot write: {}", tmp, std::strerror(e));
        }
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e = errno;
        ::unlink(tmp.c_str());
        return make_error("{}: cannot rename to {}: {}", tmp, path.string(), std::strerror(e));
    }
    return ok();
}

Result<bool> read_raw_frame(const std::filesystem::path& dir, int camera, int64_t index, cv::Mat& rgb8,
                            cv::Mat& depth) {
    const auto path = cache_raw_path(dir, camera, index);
    Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
    if (f.fd < 0) return false;
    RawHeader h{};
    struct stat st {};
    if (::fstat(f.fd, &st) != 0 || !fdio::read_all(f.fd, &h, sizeof(h)))
        return make_error("{}: cannot read its header", path.string());
    if (std::memcmp(h.magic, kMagic, sizeof(kMagic)) != 0 || h.version != kRawVersion || h.width == 0 ||
        h.height == 0 || size_t(st.st_size) != sizeof(h) + payload_bytes(h.width, h.height))
        return make_error("{}: not a raw frame of version {} ({} bytes for {}x{})", path.string(), kRawVersion,
                          st.st_size, h.width, h.height);
    SourceStamp png, exr;
    if (!stamp_of(cache_color_path(dir, camera, index), png) || !stamp_of(cache_depth_path(dir, camera, index), exr) ||
        !(png == h.png) || !(exr == h.exr))
        return false;
    // Each plane is one read, so the matrices must be continuous: create() keeps a view into a
    // larger matrix of the right size as it is.
    if (!rgb8.isContinuous()) rgb8.release();
    if (!depth.isContinuous()) depth.release();
    rgb8.create(int(h.height), int(h.width), CV_8UC3);
    depth.create(int(h.height), int(h.width), CV_32FC1);
    if (!fdio::read_all(f.fd, rgb8.data, size_t(h.width) * h.height * 3) ||
        !fdio::read_all(f.fd, depth.data, size_t(h.width) * h.height * 4))
        return make_error("{}: truncated", path.string());
    return true;
}

Result<void> play_cached_frame(const std::filesystem::path& dir, int camera, int64_t index, cv::Mat& rgb8,
                               cv::Mat& depth, CachePlayStats& stats) {
    auto raw = read_raw_frame(dir, camera, index, rgb8, depth);
    if (raw && raw.value()) {
        ++stats.raw_reads;
        return ok();
    }
    if (!raw) {
        ++stats.raw_failures;
        stats.last_failure = raw.error().message;
    }
    if (auto r = read_cached_frame(dir, camera, index, rgb8, depth); !r) return r;
    ++stats.decodes;
    if (auto w = write_raw_frame(dir, camera, index, rgb8, depth); !w) {
        ++stats.raw_failures;
        stats.last_failure = w.error().message;
    }
    return ok();
}

}  // namespace holo::synth
