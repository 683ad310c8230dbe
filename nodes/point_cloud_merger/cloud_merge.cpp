#include "nodes/point_cloud_merger/cloud_merge.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "shared/image/kawase.hpp"

namespace holo::merger {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Pose {
    double m[16];
    void apply(double x, double y, double z, float out[3]) const {
        out[0] = float(m[0] * x + m[4] * y + m[8] * z + m[12]);
        out[1] = float(m[1] * x + m[5] * y + m[9] * z + m[13]);
        out[2] = float(m[2] * x + m[6] * y + m[10] * z + m[14]);
    }
};

msgs::CloudPoint make_point(const CameraFrame& f, const Pose& pose, int u, int v, float z,
                            float radius_px, const MergeOptions& opt, uint8_t expanded) {
    msgs::CloudPoint p{};
    const msgs::CameraInfo& c = f.info;
    double x = (u + 0.5 - c.cx) / c.fx * z, y = (v + 0.5 - c.cy) / c.fy * z;
    float w[3];
    pose.apply(x, y, z, w);
    p.x = w[0]; p.y = w[1]; p.z = w[2];
    p.radius = float(opt.radius_scale * radius_px * z / c.fx);
    const uint8_t* rgb = f.color + size_t(v) * f.color_step + size_t(u) * 3;
    p.r = rgb[0]; p.g = rgb[1]; p.b = rgb[2];
    p.camera = f.camera_index;
    p.u = uint16_t(u);
    p.v = uint16_t(v);
    p.expanded = expanded;
    return p;
}

inline float depth_at(const CameraFrame& f, int u, int v) {
    return reinterpret_cast<const float*>(reinterpret_cast<const uint8_t*>(f.depth) +
                                          size_t(v) * f.depth_step)[u];
}
inline bool fg_at(const CameraFrame& f, int u, int v) {
    return f.mask[size_t(v) * f.mask_step + size_t(u)] != 0;
}
inline bool depth_ok(const CameraFrame& f, float z) {
    return z > 0.0f && std::isfinite(z) && z >= f.info.min_depth_m &&
           (f.info.max_depth_m <= 0.0f || z <= f.info.max_depth_m);
}

// Thins `pts` with pcl::VoxelGrid. The label carries the point's index so each voxel's centroid
// keeps the camera and pixel of one member (VoxelGrid keeps the most frequent label, and with
// unique labels that is a member of the voxel).
void voxel_thin(std::vector<msgs::CloudPoint>& pts, float leaf) {
    if (leaf <= 0.0f || pts.size() < 2) return;
    pcl::PointCloud<pcl::PointXYZL>::Ptr in(new pcl::PointCloud<pcl::PointXYZL>);
    in->resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
        (*in)[i].x = pts[i].x; (*in)[i].y = pts[i].y; (*in)[i].z = pts[i].z;
        (*in)[i].label = uint32_t(i);
    }
    pcl::VoxelGrid<pcl::PointXYZL> vg;
    vg.setInputCloud(in);
    vg.setLeafSize(leaf, leaf, leaf);
    vg.setDownsampleAllData(true);
    pcl::PointCloud<pcl::PointXYZL> out;
    vg.filter(out);
    std::vector<msgs::CloudPoint> thinned;
    thinned.reserve(out.size());
    // A thinned point stands for its voxel: its disc must cover the leaf, not just one pixel.
    const float min_radius = 0.5f * leaf * 1.2f;
    for (const auto& q : out) {
        if (q.label >= pts.size()) continue;
        msgs::CloudPoint p = pts[q.label];
        p.x = q.x; p.y = q.y; p.z = q.z;
        p.radius = std::max(p.radius, min_radius);
        thinned.push_back(p);
    }
    pts.swap(thinned);
}

void remove_outliers(std::vector<msgs::CloudPoint>& pts, const MergeOptions& opt) {
    if (opt.outlier == OutlierFilter::kNone || pts.size() < 4) return;
    std::vector<uint32_t> keep;
    if (opt.outlier == OutlierFilter::kStatistical) {
        statistical_inliers(pts, opt.sor_mean_k, opt.sor_stddev_mul, keep);
    } else {
        pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
        in->resize(pts.size());
        for (size_t i = 0; i < pts.size(); ++i) (*in)[i] = pcl::PointXYZ(pts[i].x, pts[i].y, pts[i].z);
        pcl::Indices idx;
        pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror;
        ror.setInputCloud(in);
        ror.setRadiusSearch(opt.ror_radius_m);
        ror.setMinNeighborsInRadius(opt.ror_min_neighbors);
        ror.filter(idx);
        keep.assign(idx.begin(), idx.end());
    }
    std::vector<msgs::CloudPoint> kept;
    kept.reserve(keep.size());
    for (auto i : keep) kept.push_back(pts[size_t(i)]);
    pts.swap(kept);
}

// The points filed by cell of a uniform grid (counting sort), for the exact k-nearest search.
struct CellIndex {
    float lo[3] = {0, 0, 0};
    float cell = 1.0f;
    int dims[3] = {1, 1, 1};
    std::vector<uint32_t> start;  ///< per cell, prefix sum into order / xyz (size cells + 1)
    std::vector<uint32_t> order;  ///< point index, by cell
    std::vector<float> xyz;       ///< the points' coordinates in that order
    std::vector<uint32_t> cell_of;

    int axis_cell(int a, float v) const {
        return std::clamp(int(std::floor((v - lo[a]) / cell)), 0, dims[a] - 1);
    }
    size_t index(int x, int y, int z) const {
        return (size_t(z) * size_t(dims[1]) + size_t(y)) * size_t(dims[0]) + size_t(x);
    }
    void build(std::span<const msgs::CloudPoint> pts, int k);
};

void CellIndex::build(std::span<const msgs::CloudPoint> pts, int k) {
    float hi[3] = {-1e30f, -1e30f, -1e30f};
    lo[0] = lo[1] = lo[2] = 1e30f;
    for (const msgs::CloudPoint& p : pts) {
        const float c[3] = {p.x, p.y, p.z};
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
    }
    // Points lie on surfaces. A first cell size from the bounds' area, then one correction from
    // the measured points per occupied cell: about k / 2 of them per cell keeps the search to
    // the 27 cells around a point (the k-th neighbour then lies within one cell).
    float ext[3];
    for (int a = 0; a < 3; ++a) ext[a] = std::max(hi[a] - lo[a], 1e-4f);
    const float area = 2.0f * (ext[0] * ext[1] + ext[1] * ext[2] + ext[0] * ext[2]);
    const float target = 0.5f * float(std::max(k, 2));
    cell = std::max(std::sqrt(area * target / float(pts.size())), 1e-4f);
    for (int pass = 0; pass < 2; ++pass) {
        for (;;) {
            for (int a = 0; a < 3; ++a) dims[a] = std::max(1, int(std::ceil(ext[a] / cell)));
            if (double(dims[0]) * dims[1] * dims[2] <= 2.0e6) break;
            cell *= 1.25f;
        }
        const size_t cells = size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]);
        start.assign(cells + 1, 0);
        cell_of.resize(pts.size());
        size_t occupied = 0;
        for (size_t i = 0; i < pts.size(); ++i) {
            const msgs::CloudPoint& p = pts[i];
            cell_of[i] = uint32_t(index(axis_cell(0, p.x), axis_cell(1, p.y), axis_cell(2, p.z)));
            occupied += start[cell_of[i] + 1]++ == 0;
        }
        if (pass == 1) break;
        const float per_cell = float(pts.size()) / float(std::max<size_t>(occupied, 1));
        const float scale = std::sqrt(target / per_cell);  // surface points: count ~ cell^2
        if (scale > 0.8f && scale < 1.25f) break;
        cell = std::max(cell * scale, 1e-4f);
    }
    const size_t cells = start.size() - 1;
    for (size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    order.resize(pts.size());
    xyz.resize(pts.size() * 3);
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t i = 0; i < pts.size(); ++i) {
        const uint32_t r = fill[cell_of[i]]++;
        order[r] = i;
        xyz[3 * r] = pts[i].x; xyz[3 * r + 1] = pts[i].y; xyz[3 * r + 2] = pts[i].z;
    }
}

// The n smallest squared distances seen so far, ascending (n = k + 1: the query point is one).
struct Nearest {
    float d[101];
    int n;
    explicit Nearest(int count) : n(count) { std::fill(d, d + n, std::numeric_limits<float>::infinity()); }
    void offer(float v) {
        if (!(v < d[n - 1])) return;
        int j = n - 1;
        for (; j > 0 && d[j - 1] > v; --j) d[j] = d[j - 1];
        d[j] = v;
    }
};

// Squared distance exactly as FLANN's L2_Simple<float> computes it (query minus point, summed in
// x, y, z order in float), so the k-nearest distances equal those of PCL's k-d tree bit for bit.
inline float squared_distance(const float* q, const float* p) {
    const float dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
    float r = dx * dx;
    r += dy * dy;
    r += dz * dz;
    return r;
}

// Visits the cells at Chebyshev distance r from c (clipped to the grid).
template <typename Fn>
void for_shell(const CellIndex& g, const int c[3], int r, Fn&& fn) {
    const int z0 = std::max(c[2] - r, 0), z1 = std::min(c[2] + r, g.dims[2] - 1);
    const int y0 = std::max(c[1] - r, 0), y1 = std::min(c[1] + r, g.dims[1] - 1);
    const int x0 = std::max(c[0] - r, 0), x1 = std::min(c[0] + r, g.dims[0] - 1);
    for (int z = z0; z <= z1; ++z)
        for (int y = y0; y <= y1; ++y) {
            const bool face = std::abs(z - c[2]) == r || std::abs(y - c[1]) == r;
            if (face) {
                for (int x = x0; x <= x1; ++x) fn(g.index(x, y, z));
            } else {
                if (c[0] - r >= 0) fn(g.index(c[0] - r, y, z));
                if (r > 0 && c[0] + r < g.dims[0]) fn(g.index(c[0] + r, y, z));
            }
        }
}

// Mean distance of the point at q to its k nearest other points, as PCL's
// StatisticalOutlierRemoval computes it (the k + 1 nearest include the point itself, which the
// sum skips; square roots in float, summed in double).
float mean_knn_distance(const CellIndex& g, const float q[3], int k) {
    Nearest best(k + 1);
    const int c[3] = {g.axis_cell(0, q[0]), g.axis_cell(1, q[1]), g.axis_cell(2, q[2])};
    const int max_r = std::max({g.dims[0], g.dims[1], g.dims[2]});
    for (int r = 0; r <= max_r; ++r) {
        for_shell(g, c, r, [&](size_t cell) {
            for (uint32_t j = g.start[cell]; j < g.start[cell + 1]; ++j)
                best.offer(squared_distance(q, &g.xyz[3 * size_t(j)]));
        });
        // Every point not visited yet lies outside the cube of cells within r: farther than the
        // nearest face of that cube that has cells beyond it (a small margin covers the rounding
        // of a point's cell). Once the (k+1)-th distance is within that, the search is complete.
        float bound = std::numeric_limits<float>::infinity();
        for (int a = 0; a < 3; ++a) {
            if (c[a] - r > 0) bound = std::min(bound, q[a] - (g.lo[a] + float(c[a] - r) * g.cell));
            if (c[a] + r < g.dims[a] - 1) bound = std::min(bound, g.lo[a] + float(c[a] + r + 1) * g.cell - q[a]);
        }
        bound -= 1e-3f * g.cell;
        if (bound == std::numeric_limits<float>::infinity() || (bound > 0.0f && best.d[k] <= bound * bound)) break;
    }
    double sum = 0.0;
    for (int j = 1; j <= k; ++j) sum += std::sqrt(best.d[j]);
    return float(sum / double(k));
}

// Mean k-nearest distance of every point of one cell (cell index `cell`, its points rows
// [r0, r1) of the grid's order): the candidates of the 3x3x3 block of cells around it are gathered
// once and the squared distances to all of them computed in one loop per point (the same float
// operations as squared_distance); a point whose (k+1)-th distance is not proven to lie within the
// block (fewer candidates, or a nearer unvisited cell possible) is searched on its own.
void cell_mean_knn(const CellIndex& g, uint32_t cell, uint32_t r0, uint32_t r1, int k,
                   std::vector<float>& out) {
    static thread_local std::vector<float> cx, cy, cz, d2, sel;
    const int c[3] = {int(cell % uint32_t(g.dims[0])), int(cell / uint32_t(g.dims[0]) % uint32_t(g.dims[1])),
                      int(cell / (uint32_t(g.dims[0]) * uint32_t(g.dims[1])))};
    cx.clear();
    cy.clear();
    cz.clear();
    for (int r = 0; r <= 1; ++r)
        for_shell(g, c, r, [&](size_t nb) {
            for (uint32_t j = g.start[nb]; j < g.start[nb + 1]; ++j) {
                cx.push_back(g.xyz[3 * size_t(j)]);
                cy.push_back(g.xyz[3 * size_t(j) + 1]);
                cz.push_back(g.xyz[3 * size_t(j) + 2]);
            }
        });
    const size_t m = cx.size();
    d2.resize(m);
    sel.resize(m + 1);
    const float cell2 = g.cell * g.cell;
    // The block's faces that have cells beyond them, as in mean_knn_distance at r = 1.
    float face_lo[3], face_hi[3];
    for (int a = 0; a < 3; ++a) {
        face_lo[a] = c[a] - 1 > 0 ? g.lo[a] + float(c[a] - 1) * g.cell : -std::numeric_limits<float>::infinity();
        face_hi[a] = c[a] + 1 < g.dims[a] - 1 ? g.lo[a] + float(c[a] + 2) * g.cell : std::numeric_limits<float>::infinity();
    }
    for (uint32_t r = r0; r < r1; ++r) {
        const float* q = &g.xyz[3 * size_t(r)];
        const float qx = q[0], qy = q[1], qz = q[2];
        size_t near = 0;
        for (size_t j = 0; j < m; ++j) {
            const float dx = qx - cx[j], dy = qy - cy[j], dz = qz - cz[j];
            float v = dx * dx;
            v += dy * dy;
            v += dz * dz;
            d2[j] = v;
            near += v < cell2;
        }
        // When k + 1 candidates lie within one cell's width, the k + 1 nearest are among them:
        // only those are sorted in (gathered without a branch per candidate).
        Nearest best(k + 1);
        if (near >= size_t(k + 1)) {
            size_t n = 0;
            for (size_t j = 0; j < m; ++j) {
                sel[n] = d2[j];
                n += d2[j] < cell2;
            }
            for (size_t j = 0; j < n; ++j) best.offer(sel[j]);
        } else {
            for (size_t j = 0; j < m; ++j) best.offer(d2[j]);
        }
        float bound = std::numeric_limits<float>::infinity();
        for (int a = 0; a < 3; ++a) {
            bound = std::min(bound, q[a] - face_lo[a]);
            bound = std::min(bound, face_hi[a] - q[a]);
        }
        bound -= 1e-3f * g.cell;
        if (bound == std::numeric_limits<float>::infinity() || (bound > 0.0f && best.d[k] <= bound * bound)) {
            double sum = 0.0;
            for (int j = 1; j <= k; ++j) sum += std::sqrt(best.d[j]);
            out[g.order[r]] = float(sum / double(k));
        } else {
            out[g.order[r]] = mean_knn_distance(g, q, k);
        }
    }
}

}  // namespace

void statistical_inliers(std::span<const msgs::CloudPoint> pts, int k, float stddev_mul,
                         std::vector<uint32_t>& keep) {
    statistical_inliers(pts, k, stddev_mul, keep, false);
}

void statistical_inliers(std::span<const msgs::CloudPoint> pts, int k, float stddev_mul,
                         std::vector<uint32_t>& keep, bool per_point) {
    keep.clear();
    k = std::clamp(k, 1, 100);
    if (pts.size() <= size_t(k)) {  // fewer points than neighbours: PCL's own behaviour
        statistical_inliers_pcl(pts, k, stddev_mul, keep);
        return;
    }
    static thread_local CellIndex grid;  // reused: no allocation per cloud once grown
    static thread_local std::vector<float> distances;
    grid.build(pts, k);
    distances.resize(pts.size());
    if (per_point) {
        for (size_t r = 0; r < pts.size(); ++r)
            distances[grid.order[r]] = mean_knn_distance(grid, &grid.xyz[3 * r], k);
    } else {
        for (uint32_t r0 = 0; r0 < pts.size();) {  // the points of one cell are consecutive
            const uint32_t cell = grid.cell_of[grid.order[r0]];
            const uint32_t r1 = grid.start[cell + 1];
            cell_mean_knn(grid, cell, r0, r1, k, distances);
            r0 = r1;
        }
    }
    double sum = 0, sq_sum = 0;
    for (const float& d : distances) {
        sum += d;
        sq_sum += d * d;
    }
    const double n = double(distances.size());
    const double stddev = std::sqrt((sq_sum - sum * sum / n) / (n - 1));
    const double threshold = sum / n + double(stddev_mul) * stddev;
    for (uint32_t i = 0; i < pts.size(); ++i)
        if (!(distances[i] > threshold)) keep.push_back(i);
}

void statistical_inliers_pcl(std::span<const msgs::CloudPoint> pts, int k, float stddev_mul,
                             std::vector<uint32_t>& keep) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
    in->resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) (*in)[i] = pcl::PointXYZ(pts[i].x, pts[i].y, pts[i].z);
    pcl::Indices idx;
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;  // FLANN k-d tree inside
    sor.setInputCloud(in);
    sor.setMeanK(k);
    sor.setStddevMulThresh(stddev_mul);
    sor.filter(idx);
    keep.assign(idx.begin(), idx.end());
}

namespace {

// The rows y0..y1 and columns x0..x1 (inclusive) that hold the mask's foreground.
struct MaskBox {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return y1 < y0; }
};

MaskBox mask_box(const CameraFrame& f) {
    MaskBox b;
    b.x0 = f.width;
    b.y0 = f.height;
    for (int v = 0; v < f.height; ++v) {
        const uint8_t* m = f.mask + size_t(v) * f.mask_step;
        int first = -1;
        for (int u = 0; u < f.width; ++u)
            if (m[u]) {
                first = u;
                break;
            }
        if (first < 0) continue;
        int last = first;
        for (int u = f.width - 1; u > first; --u)
            if (m[u]) {
                last = u;
                break;
            }
        b.x0 = std::min(b.x0, first);
        b.x1 = std::max(b.x1, last);
        b.y0 = std::min(b.y0, v);
        b.y1 = v;
    }
    return b.x1 < 0 ? MaskBox{} : b;
}

// border_depth over the mask's box (no foreground pixel lies outside it; the same pixels are
// summed in the same order).
float border_depth_in(const CameraFrame& f, const MaskBox& b) {
    double sum = 0.0;
    size_t n = 0;
    for (int v = b.y0; v <= b.y1; ++v)
        for (int u = b.x0; u <= b.x1; ++u) {
            if (!fg_at(f, u, v)) continue;
            bool edge = (u == 0 || !fg_at(f, u - 1, v)) || (u == f.width - 1 || !fg_at(f, u + 1, v)) ||
                        (v == 0 || !fg_at(f, u, v - 1)) || (v == f.height - 1 || !fg_at(f, u, v + 1));
            if (!edge) continue;
            float z = depth_at(f, u, v);
            if (!depth_ok(f, z)) continue;
            sum += z;
            ++n;
        }
    return n ? float(sum / double(n)) : 0.0f;
}

// The two texels sample_bilinear reads along one axis of n texels at continuous coordinate x.
inline void bilinear_taps(float x, int n, int& a, int& b) {
    const int x0 = int(std::floor(x - 0.5f));
    a = std::clamp(x0, 0, n - 1);
    b = std::clamp(x0 + 1, 0, n - 1);
}

}  // namespace

float border_depth(const CameraFrame& f) { return border_depth_in(f, mask_box(f)); }

msgs::CloudPoint lift_point(const CameraFrame& f, int u, int v, float z, float radius_px,
                            const MergeOptions& opt, uint8_t expanded) {
    Pose pose;
    std::copy(f.info.world_from_camera, f.info.world_from_camera + 16, pose.m);
    return make_point(f, pose, u, v, z, radius_px, opt, expanded);
}

void expand_border(std::span<const CameraFrame> frames, const MergeOptions& opt,
                   std::vector<msgs::CloudPoint>& extra, float d_bor_m[4]) {
    extra.clear();
    const int es = std::max(opt.expand_stride, 1);
    static thread_local image::ImageF mask;  // reused: no allocation per cloud once sized
    static thread_local std::vector<image::ImageF> rho_g;
    static thread_local std::vector<uint8_t> row_live, col_live, u_live;
    // Where `mask` may hold a 1 (the box of the last camera converted into it): outside the union
    // of that box and this camera's, both the old and the new float mask are 0, so only the union
    // is written (the same float mask as converting every pixel).
    static thread_local MaskBox written;
    for (const CameraFrame& f : frames) {
        const MaskBox box = mask_box(f);
        const float d_bor = border_depth_in(f, box);
        if (f.camera_index < 4) d_bor_m[f.camera_index] = d_bor;
        if (d_bor <= 0.0f) continue;
        if (mask.width != f.width || mask.height != f.height) {
            mask = image::ImageF(f.width, f.height);
            written = MaskBox{};
        }
        MaskBox u = box;
        if (!written.empty()) {
            if (u.empty()) {
                u = written;
            } else {
                u.x0 = std::min(u.x0, written.x0);
                u.x1 = std::max(u.x1, written.x1);
                u.y0 = std::min(u.y0, written.y0);
                u.y1 = std::max(u.y1, written.y1);
            }
        }
        for (int v = u.y0; v <= u.y1; ++v) {
            float* row = &mask.px[size_t(v) * size_t(f.width)];
            const uint8_t* m = f.mask + size_t(v) * f.mask_step;
            for (int x = u.x0; x <= u.x1; ++x) row[x] = m[x] ? 1.0f : 0.0f;
        }
        written = box;
        image::build_weight_pyramid(mask, opt.expand_levels, rho_g);
        const int top = int(rho_g.size()) - 1;
        const image::ImageF& layer = rho_g[size_t(top)];
        // The top layer's rows and columns that hold a non-zero weight: a sample whose bilinear
        // taps all lie in other rows, or all in other columns, reads 0 and is not in the band.
        row_live.assign(size_t(layer.height), 0);
        col_live.assign(size_t(layer.width), 0);
        for (int y = 0; y < layer.height; ++y)
            for (int x = 0; x < layer.width; ++x)
                if (layer.at(x, y) != 0.0f) row_live[size_t(y)] = col_live[size_t(x)] = 1;
        const float s = 1.0f / float(1 << top);  // as sample_layer scales
        u_live.assign(size_t(f.width), 0);
        for (int u = es / 2; u < f.width; u += es) {
            int a, b;
            bilinear_taps((float(u) + 0.5f) * s, layer.width, a, b);
            u_live[size_t(u)] = col_live[size_t(a)] | col_live[size_t(b)];
        }
        Pose pose;
        std::copy(f.info.world_from_camera, f.info.world_from_camera + 16, pose.m);
        for (int v = es / 2; v < f.height; v += es) {
            int a, b;
            bilinear_taps((float(v) + 0.5f) * s, layer.height, a, b);
            if (!row_live[size_t(a)] && !row_live[size_t(b)]) continue;
            for (int u = es / 2; u < f.width; u += es) {
                if (!u_live[size_t(u)]) continue;
                float w = image::sample_layer(layer, top, u + 0.5f, v + 0.5f);
                if (!(w > 1e-4f && w < 1.0f - 1e-4f)) continue;
                // Pixels already in the cloud keep their measured depth.
                if (fg_at(f, u, v) && depth_ok(f, depth_at(f, u, v))) continue;
                extra.push_back(make_point(f, pose, u, v, d_bor, float(es), opt, 1));
            }
        }
    }
}

void merge(std::span<const CameraFrame> frames, const MergeOptions& opt,
           std::vector<msgs::CloudPoint>& out, MergeStats& stats) {
    stats = MergeStats{};
    out.clear();
    auto t0 = std::chrono::steady_clock::now();
    const int stride = std::max(opt.pixel_stride, 1);
    for (const CameraFrame& f : frames) {
        Pose pose;
        std::copy(f.info.world_from_camera, f.info.world_from_camera + 16, pose.m);
        for (int v = 0; v < f.height; v += stride)
            for (int u = 0; u < f.width; u += stride) {
                if (!fg_at(f, u, v)) continue;
                float z = depth_at(f, u, v);
                if (!depth_ok(f, z)) continue;
                out.push_back(make_point(f, pose, u, v, z, float(stride), opt, 0));
            }
    }
    stats.lifted = uint32_t(out.size());
    stats.lift_ms = ms_since(t0);

    t0 = std::chrono::steady_clock::now();
    voxel_thin(out, opt.voxel_leaf_m);
    stats.after_voxel = uint32_t(out.size());
    stats.voxel_ms = ms_since(t0);

    t0 = std::chrono::steady_clock::now();
    remove_outliers(out, opt);
    stats.after_outlier = uint32_t(out.size());
    stats.outlier_ms = ms_since(t0);

    t0 = std::chrono::steady_clock::now();
    if (opt.expand) {
        static thread_local std::vector<msgs::CloudPoint> extra;
        expand_border(frames, opt, extra, stats.d_bor_m);
        voxel_thin(extra, opt.voxel_leaf_m);
        stats.expanded = uint32_t(extra.size());
        out.insert(out.end(), extra.begin(), extra.end());
    }
    stats.expand_ms = ms_since(t0);

    if (opt.max_points > 0 && out.size() > opt.max_points) {
        // Even subsampling over the whole cloud; the survivors' discs grow to cover the gaps.
        const double step = double(out.size()) / double(opt.max_points);
        const float grow = float(std::sqrt(step));
        std::vector<msgs::CloudPoint> kept;
        kept.reserve(opt.max_points);
        for (uint32_t i = 0; i < opt.max_points; ++i) {
            msgs::CloudPoint p = out[size_t(double(i) * step)];
            p.radius *= grow;
            kept.push_back(p);
        }
        stats.budget_dropped = uint32_t(out.size() - kept.size());
        out.swap(kept);
    }
    stats.output = uint32_t(out.size());
}

}  // namespace holo::merger
