#include "nodes/temporal_depth_filter/pull_push_filter.hpp"

#include <algorithm>
#include <limits>

#include <opencv2/core/utility.hpp>

#include "msgs/mask_box.hpp"
#include "shared/core/check.hpp"

namespace holo::tdf {

namespace {

double ms_since(int64_t t0) {
    return double(cv::getTickCount() - t0) * 1000.0 / cv::getTickFrequency();
}

}  // namespace

void reuse_or_detach(cv::Mat& buffer) {
    if (buffer.u != nullptr && buffer.u->refcount > 1) buffer.release();  // someone else holds it
}

DiscretePdf::DiscretePdf(int bins, float max_value)
    : hist_(size_t(std::max(bins, 1)), 0), cum_(size_t(std::max(bins, 1)), 0.0f),
      max_(max_value), inv_width_(float(std::max(bins, 1)) / max_value) {
    HOLO_CHECK(max_value > 0.0f, "DiscretePdf max %g must be > 0", double(max_value));
}

void DiscretePdf::add(float x) {
    if (!(x >= 0.0f)) return;  // also drops NaN
    const int b = std::min(int(x * inv_width_), int(hist_.size()) - 1);
    ++hist_[size_t(b)];
    ++count_;
}

void DiscretePdf::finalize() {
    uint64_t run = 0;
    for (size_t b = 0; b < hist_.size(); ++b) {
        run += hist_[b];
        cum_[b] = count_ > 0 ? float(double(run) / double(count_)) : 0.0f;
    }
}

float DiscretePdf::cdf(float x) const {
    if (count_ == 0 || hist_.empty()) return 0.0f;
    if (!(x > 0.0f)) {
        // P(X <= 0): the share of the first bin that sits at zero is unknown; interpolation gives 0.
        return 0.0f;
    }
    const float pos = x * inv_width_;
    const int b = int(pos);
    if (b >= int(cum_.size())) return 1.0f;
    const float lo = b > 0 ? cum_[size_t(b - 1)] : 0.0f;
    return lo + (cum_[size_t(b)] - lo) * (pos - float(b));
}

void DiscretePdf::clear() {
    std::fill(hist_.begin(), hist_.end(), 0);
    std::fill(cum_.begin(), cum_.end(), 0.0f);
    count_ = 0;
}

bool find_precursor(int u, int v, const cv::Mat& flow, const cv::Mat& prev_mask, int* pu, int* pv) {
    const cv::Vec2f f = flow.at<cv::Vec2f>(v, u);
    if (!std::isfinite(f[0]) || !std::isfinite(f[1])) return false;
    // Nearest pixel, not bilinear: a precursor is one real pixel whose colour and depth are
    // compared, and mixing depths across an edge would invent a depth no surface has (R1).
    const float x = float(u) + f[0];
    const float y = float(v) + f[1];
    const int iu = int(std::lround(x));
    const int iv = int(std::lround(y));
    if (iu < 0 || iv < 0 || iu >= flow.cols || iv >= flow.rows) return false;
    if (!prev_mask.empty() && prev_mask.at<uint8_t>(iv, iu) == 0) return false;
    *pu = iu;
    *pv = iv;
    return true;
}

int sanitize_depth(cv::Mat& depth, float min_depth_m, float max_depth_m, const cv::Mat& keep) {
    HOLO_CHECK(depth.type() == CV_32F, "depth must be CV_32F, got type %d", depth.type());
    HOLO_CHECK(keep.empty() || (keep.type() == CV_8U && keep.size() == depth.size()),
               "sanitize_depth: keep type %d %dx%d for depth %dx%d", keep.type(), keep.cols, keep.rows,
               depth.cols, depth.rows);
    int replaced = 0;
    for (int v = 0; v < depth.rows; ++v) {
        float* row = depth.ptr<float>(v);
        const uint8_t* k = keep.empty() ? nullptr : keep.ptr<uint8_t>(v);
        for (int u = 0; u < depth.cols; ++u) {
            if (k != nullptr && k[u] != 0) continue;
            const float d = row[u];
            // NaN fails both comparisons, so it is caught by the negated form.
            if (!(d >= min_depth_m && d <= max_depth_m)) {
                if (d != 0.0f && !(d < 0.0f)) ++replaced;  // 0 and too close are codes, not faults
                row[u] = 0.0f;
            }
        }
    }
    return replaced;
}

int resolve_too_close(cv::Mat& depth, const cv::Mat& mask, float prior_m, cv::Mat* taken) {
    HOLO_CHECK(depth.type() == CV_32F && mask.type() == CV_8U && depth.size() == mask.size(),
               "resolve_too_close: depth type %d %dx%d, mask type %d %dx%d", depth.type(), depth.cols,
               depth.rows, mask.type(), mask.cols, mask.rows);
    if (taken != nullptr) {  // reuses the caller's buffer frame after frame (create keeps it)
        taken->create(depth.size(), CV_8U);
        taken->setTo(0);
    }
    if (!(prior_m > 0.0f)) return 0;
    int n = 0;
    for (int v = 0; v < depth.rows; ++v) {
        float* row = depth.ptr<float>(v);
        const uint8_t* m = mask.ptr<uint8_t>(v);
        uint8_t* t = taken != nullptr ? taken->ptr<uint8_t>(v) : nullptr;
        for (int u = 0; u < depth.cols; ++u) {
            if (m[u] != 0 && row[u] < 0.0f) {
                row[u] = prior_m;
                if (t != nullptr) t[u] = 255;
                ++n;
            }
        }
    }
    return n;
}

namespace {

// Values sanitize_depth() counts as faults (NaN and out of range; 0 and too close are codes).
inline int count_invalid(const float* row, int u0, int u1, float lo, float hi) {
    int n = 0;
    for (int u = u0; u < u1; ++u) {
        const float d = row[u];
        n += int(!(d >= lo && d <= hi) & (d != 0.0f) & !(d < 0.0f));
    }
    return n;
}

}  // namespace

void prepare_depth(const cv::Mat& depth, const cv::Mat& mask, float prior_m, float min_depth_m,
                   float max_depth_m, cv::Mat& out, cv::Mat& taken, int* too_close, int* sanitized) {
    prepare_depth(depth, mask, prior_m, min_depth_m, max_depth_m, LayerBox::whole(depth.cols, depth.rows), out,
                  taken, too_close, sanitized);
}

void prepare_depth(const cv::Mat& depth, const cv::Mat& mask, float prior_m, float min_depth_m,
                   float max_depth_m, const LayerBox& box, cv::Mat& out, cv::Mat& taken, int* too_close,
                   int* sanitized) {
    HOLO_CHECK(depth.type() == CV_32F && mask.type() == CV_8U && depth.size() == mask.size(),
               "prepare_depth: depth type %d %dx%d, mask type %d %dx%d", depth.type(), depth.cols,
               depth.rows, mask.type(), mask.cols, mask.rows);
    out.create(depth.size(), CV_32F);  // reused frame after frame
    taken.create(depth.size(), CV_8U);
    taken.setTo(0);
    const bool resolve = prior_m > 0.0f;
    int n = 0, replaced = 0;
    for (int v = 0; v < depth.rows; ++v) {
        const float* in = depth.ptr<float>(v);
        if (box.empty() || v < box.y0 || v > box.y1) {
            replaced += count_invalid(in, 0, depth.cols, min_depth_m, max_depth_m);
            continue;
        }
        replaced += count_invalid(in, 0, box.x0, min_depth_m, max_depth_m);
        replaced += count_invalid(in, box.x1 + 1, depth.cols, min_depth_m, max_depth_m);
        const uint8_t* m = mask.ptr<uint8_t>(v);
        float* o = out.ptr<float>(v);
        uint8_t* t = taken.ptr<uint8_t>(v);
        for (int u = box.x0; u <= box.x1; ++u) {
            float d = in[u];
            if (resolve && m[u] != 0 && d < 0.0f) {  // resolve_too_close
                d = prior_m;
                t[u] = 255;
                ++n;
            } else if (!(d >= min_depth_m && d <= max_depth_m)) {  // sanitize_depth, NaN included
                if (d != 0.0f && !(d < 0.0f)) ++replaced;
                d = 0.0f;
            }
            o[u] = d;
        }
    }
    *too_close = n;
    *sanitized = replaced;
}

void bound_too_close(cv::Mat& depth, const cv::Mat& taken, float prior_m) {
    if (taken.empty() || !(prior_m > 0.0f)) return;
    HOLO_CHECK(depth.type() == CV_32F && taken.type() == CV_8U && depth.size() == taken.size(),
               "bound_too_close: depth type %d %dx%d, taken type %d %dx%d", depth.type(), depth.cols,
               depth.rows, taken.type(), taken.cols, taken.rows);
    for (int v = 0; v < depth.rows; ++v) {
        float* row = depth.ptr<float>(v);
        const uint8_t* t = taken.ptr<uint8_t>(v);
        for (int u = 0; u < depth.cols; ++u)
            if (t[u] != 0 && row[u] > prior_m) row[u] = prior_m;
    }
}

namespace {

// Pixels per layer below which a pull or push runs on the calling thread: waking the pool costs
// more than the few rows it would share (the result is the same either way).
constexpr int kParallelPixels = 16384;

template <typename Fn>
void for_rows(const LayerBox& b, bool small_serial, Fn&& fn) {
    if (b.empty()) return;
    if (small_serial && b.width() * b.height() < kParallelPixels) {
        fn(cv::Range(b.y0, b.y1 + 1));
        return;
    }
    cv::parallel_for_(cv::Range(b.y0, b.y1 + 1), fn);
}

// Empties (depth 0, confidence 1) the one-pixel ring around `b` inside the layer: the pairs a
// pull of the next layer's box reads beyond `b` (every pair outside the box is empty).
void empty_ring(PairLayer& l, const LayerBox& b) {
    if (b.empty()) return;
    const int w = l.depth.cols, h = l.depth.rows;
    auto clear = [&](int u, int v) {
        if (u < 0 || v < 0 || u >= w || v >= h) return;
        l.depth.at<float>(v, u) = 0.0f;
        l.confidence.at<float>(v, u) = 1.0f;
    };
    for (int u = b.x0 - 1; u <= b.x1 + 1; ++u) clear(u, b.y0 - 1), clear(u, b.y1 + 1);
    for (int v = b.y0; v <= b.y1; ++v) clear(b.x0 - 1, v), clear(b.x1 + 1, v);
}

}  // namespace

LayerBox LayerBox::whole(int w, int h) { return LayerBox{0, 0, w - 1, h - 1}; }

LayerBox LayerBox::of_mask(const cv::Mat& mask) {
    const msgs::PixelBox b = msgs::mask_box(mask.data, mask.step, mask.cols, mask.rows);
    return b.empty() ? LayerBox{} : LayerBox{b.x0, b.y0, b.x1, b.y1};
}

LayerBox LayerBox::parent() const {
    return empty() ? LayerBox{} : LayerBox{x0 / 2, y0 / 2, x1 / 2, y1 / 2};
}

void pull_layer(const PairLayer& fine, PairLayer& coarse, float tolerance) {
    pull_layer(fine, coarse, tolerance, LayerBox::whole(fine.depth.cols, fine.depth.rows), false);
}

void pull_layer(const PairLayer& fine, PairLayer& coarse, float tolerance, const LayerBox& fine_box,
                bool small_serial) {
    const int w = (fine.depth.cols + 1) / 2;
    const int h = (fine.depth.rows + 1) / 2;
    coarse.depth.create(h, w, CV_32F);
    coarse.confidence.create(h, w, CV_32F);
    const LayerBox box = fine_box.parent();
    for_rows(box, small_serial, [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            float* cd = coarse.depth.ptr<float>(y);
            float* cc = coarse.confidence.ptr<float>(y);
            const int v0 = 2 * y;
            const int v1 = std::min(v0 + 1, fine.depth.rows - 1);
            for (int x = box.x0; x <= box.x1; ++x) {
                const int u0 = 2 * x;
                const int u1 = std::min(u0 + 1, fine.depth.cols - 1);
                float d[4], c[4];
                int n = 0;
                auto take = [&](int u, int v) {
                    const float dv = fine.depth.at<float>(v, u);
                    if (dv > 0.0f) {
                        d[n] = dv;
                        c[n] = fine.confidence.at<float>(v, u);
                        ++n;
                    }
                };
                // A block at the right or bottom edge of an odd-sized layer has fewer pixels; the
                // clamped index would repeat one, so it is taken only once.
                take(u0, v0);
                if (u1 != u0) take(u1, v0);
                if (v1 != v0) {
                    take(u0, v1);
                    if (u1 != u0) take(u1, v1);
                }
                if (n == 0) {
                    cd[x] = 0.0f;
                    cc[x] = 1.0f;
                    continue;
                }
                float cmin = c[0];
                for (int k = 1; k < n; ++k) cmin = std::min(cmin, c[k]);
                float sd = 0.0f, sc = 0.0f;
                int m = 0;
                for (int k = 0; k < n; ++k) {
                    if (c[k] <= cmin + tolerance) {
                        sd += d[k];
                        sc += c[k];
                        ++m;
                    }
                }
                cd[x] = sd / float(m);
                cc[x] = sc / float(m);
            }
        }
    });
    if (box.x0 > 0 || box.y0 > 0 || box.x1 < w - 1 || box.y1 < h - 1) empty_ring(coarse, box);
}

void push_layer(const PairLayer& coarse, PairLayer& fine, PushMode mode, const cv::Mat& mask,
                float keep_within) {
    push_layer(coarse, fine, mode, mask, keep_within, LayerBox::whole(fine.depth.cols, fine.depth.rows), false);
}

void push_layer(const PairLayer& coarse, PairLayer& fine, PushMode mode, const cv::Mat& mask,
                float keep_within, const LayerBox& box, bool small_serial) {
    HOLO_CHECK(coarse.depth.cols == (fine.depth.cols + 1) / 2 &&
                   coarse.depth.rows == (fine.depth.rows + 1) / 2,
               "push: coarse %dx%d does not match fine %dx%d", coarse.depth.cols,
               coarse.depth.rows, fine.depth.cols, fine.depth.rows);
    for_rows(box, small_serial, [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            float* fd = fine.depth.ptr<float>(v);
            float* fc = fine.confidence.ptr<float>(v);
            const float* pd = coarse.depth.ptr<float>(v / 2);
            const float* pc = coarse.confidence.ptr<float>(v / 2);
            const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(v);
            for (int u = box.x0; u <= box.x1; ++u) {
                if (m != nullptr && m[u] == 0) continue;
                const float parent = pd[u / 2];
                if (parent <= 0.0f) continue;
                if (fd[u] <= 0.0f) {
                    fd[u] = parent;
                    fc[u] = pc[u / 2];
                } else if (mode == PushMode::kBlend) {
                    const float p = fc[u];
                    // R11: a pair without a usable precursor (confidence 1) keeps its own depth
                    // unless it is an outlier against the coarser estimate (a flying pixel).
                    if (keep_within > 0.0f && p >= 1.0f && std::fabs(fd[u] - parent) <= keep_within) continue;
                    fd[u] = (1.0f - p) * fd[u] + p * parent;
                }
            }
        }
    });
}

namespace {
// The output's masking (0 outside phi_i or where nothing was filled) applied to a layer-1 result.
void state_depth_from(const PairLayer& l1, const cv::Mat& mask, cv::Mat& out) {
    l1.depth.copyTo(out);
    for (int v = 0; v < out.rows; ++v) {
        const uint8_t* m = mask.ptr<uint8_t>(v);
        float* od = out.ptr<float>(v);
        for (int u = 0; u < out.cols; ++u)
            if (m[u] == 0 || od[u] <= 0.0f) od[u] = 0.0f;
    }
}
}  // namespace

PullPushFilter::PullPushFilter(const PullPushParams& params)
    : params_(params),
      pdf_alpha_(params.pdf_bins, kMaxColorDistance),
      pdf_depth_(params.pdf_bins, params.depth_diff_max_m) {
    HOLO_CHECK(params.levels >= 1, "levels %d must be >= 1", params.levels);
    HOLO_CHECK(params.warmup_frames >= 1, "warmup_frames %d must be >= 1", params.warmup_frames);
}

void PullPushFilter::reset() {
    pdf_alpha_.clear();
    pdf_depth_.clear();
    frame_index_ = 0;
    warmup_done_ = 0;
    prev_color_.release();
    prev_depth_.release();
    prev_mask_.release();
}

void PullPushFilter::build_layer1(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                                  const cv::Mat& flow, bool gather, bool correct, const LayerBox& region) {
    PairLayer& l1 = pyramid_[0];
    const bool have_prev = !flow.empty() && !prev_depth_.empty();
    if (gather) {
        alpha_samples_.create(depth.size(), CV_32F);
        diff_samples_.create(depth.size(), CV_32F);
    }
    if (region.empty()) return;
    cv::parallel_for_(cv::Range(region.y0, region.y1 + 1), [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            const float* dr = depth.ptr<float>(v);
            const uint8_t* mr = mask.ptr<uint8_t>(v);
            const uint8_t* cr = color.ptr<uint8_t>(v);
            float* od = l1.depth.ptr<float>(v);
            float* oc = l1.confidence.ptr<float>(v);
            float* as = gather ? alpha_samples_.ptr<float>(v) : nullptr;
            float* ds = gather ? diff_samples_.ptr<float>(v) : nullptr;
            for (int u = region.x0; u <= region.x1; ++u) {
                if (as != nullptr) as[u] = ds[u] = -1.0f;
                // Only the foreground of phi_i enters the pyramid, so a hole is filled from the
                // figure's own depth and never from the wall behind it (R5).
                if (mr[u] == 0) {
                    od[u] = 0.0f;
                    oc[u] = 1.0f;
                    continue;
                }
                const float d = dr[u];
                od[u] = d;
                oc[u] = 1.0f;
                int pu = 0, pv = 0;
                if (!have_prev || !find_precursor(u, v, flow, prev_mask_, &pu, &pv)) continue;
                const float alpha = color_distance(cr + 3 * u, prev_color_.ptr<uint8_t>(pv) + 3 * pu);
                const float d_pre = prev_depth_.at<float>(pv, pu);
                // R10: a depth jump larger than the surface can make between two frames means
                // the flow matched another surface (or the figure moved in depth): no precursor.
                if (params_.max_depth_jump_m > 0.0f && d > 0.0f &&
                    (d_pre <= 0.0f || std::fabs(d - d_pre) > params_.max_depth_jump_m)) {
                    continue;
                }
                if (as != nullptr) {
                    as[u] = alpha;
                    if (d > 0.0f && d_pre > 0.0f) ds[u] = std::fabs(d - d_pre);
                }
                if (!correct) continue;
                oc[u] = pdf_alpha_.cdf(alpha);
                if (d_pre <= 0.0f) continue;
                if (d > 0.0f) {
                    const float p = std::min(pdf_depth_.cdf(std::fabs(d - d_pre)), params_.max_precursor_weight);
                    od[u] = (1.0f - p) * d + p * d_pre;
                } else if (params_.hole_from_precursor) {
                    // A missing depth treated as an infinitely large |d|: P_|d| = 1 and the
                    // corrected depth is the precursor's (R4, optional).
                    od[u] = d_pre;
                }
            }
        }
    });
}

void PullPushFilter::process(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                             const cv::Mat& flow, cv::Mat& out_depth, cv::Mat& out_confidence) {
    // The output planes are kept from frame to frame (no allocation, no fresh pages to fault in)
    // while the caller has let go of the last ones; a caller that still holds them gets new ones.
    reuse_or_detach(out_depth_buf_);
    reuse_or_detach(out_conf_buf_);
    out_depth_buf_.create(depth.size(), CV_32F);
    out_conf_buf_.create(depth.size(), CV_32F);
    process_into(color, depth, mask, flow, out_depth_buf_, out_conf_buf_);
    out_depth = out_depth_buf_;
    out_confidence = out_conf_buf_;
}

void PullPushFilter::process_into(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                                  const cv::Mat& flow, const cv::Mat& out_depth, const cv::Mat& out_confidence) {
    HOLO_CHECK(color.type() == CV_8UC3 && depth.type() == CV_32F && mask.type() == CV_8U,
               "types color %d depth %d mask %d", color.type(), depth.type(), mask.type());
    HOLO_CHECK(color.size() == depth.size() && mask.size() == depth.size(),
               "plane sizes differ: color %dx%d depth %dx%d mask %dx%d", color.cols, color.rows,
               depth.cols, depth.rows, mask.cols, mask.rows);
    HOLO_CHECK(flow.empty() || (flow.type() == CV_32FC2 && flow.size() == depth.size()),
               "flow type %d size %dx%d", flow.type(), flow.cols, flow.rows);
    HOLO_CHECK(out_depth.type() == CV_32F && out_confidence.type() == CV_32F && out_depth.size() == depth.size() &&
                   out_confidence.size() == depth.size(),
               "output planes: depth type %d %dx%d, confidence type %d %dx%d for a %dx%d frame", out_depth.type(),
               out_depth.cols, out_depth.rows, out_confidence.type(), out_confidence.cols, out_confidence.rows,
               depth.cols, depth.rows);
    if (!prev_depth_.empty() && prev_depth_.size() != depth.size()) reset();

    int64_t t0 = cv::getTickCount();
    // Levels beyond a 1x1 layer add nothing; cap them for tiny images.
    int levels = 1;
    for (int w = depth.cols, h = depth.rows; levels < params_.levels && (w > 1 || h > 1); ++levels) {
        w = (w + 1) / 2;
        h = (h + 1) / 2;
    }
    // Only the mask's box and its ancestors matter: every pair outside them is empty, and the
    // output keeps only pixels of the mask (params_.whole_layers: every layer in full instead).
    boxes_.resize(size_t(levels));
    boxes_[0] = params_.whole_layers ? LayerBox::whole(depth.cols, depth.rows) : LayerBox::of_mask(mask);
    const LayerBox& b = boxes_[0];
    // R14 and the invalid values, on a copy of the depth reused frame after frame; layer 1 reads
    // it only inside the box.
    prepare_depth(depth, mask, params_.too_close_depth_m, params_.min_depth_m, params_.max_depth_m, b, depth_work_,
                  too_close_taken_, &too_close_, &sanitized_);
    const cv::Mat& d = depth_work_;

    pyramid_.resize(size_t(levels));
    pyramid_[0].depth.create(d.size(), CV_32F);
    pyramid_[0].confidence.create(d.size(), CV_32F);

    // Frame 0 has no precursor. Frames 1..C gather the distributions (R3); after that they are
    // held and every frame is corrected with them.
    const bool have_prev = !flow.empty() && !prev_depth_.empty();
    const bool gather = have_prev && warmup_done_ < params_.warmup_frames;
    const bool correct = have_prev && !gather;
    // Layer 1 over the box and the one-pixel ring around it that the first pull reads; the pairs
    // beyond are never read. The warm-up's samples are gathered over the whole frame.
    LayerBox region = LayerBox::whole(d.cols, d.rows);
    if (!gather && !b.empty())
        region = LayerBox{std::max(b.x0 - 1, 0), std::max(b.y0 - 1, 0), std::min(b.x1 + 1, d.cols - 1),
                          std::min(b.y1 + 1, d.rows - 1)};
    else if (!gather)
        region = LayerBox{};
    build_layer1(color, d, mask, flow, gather, correct, region);
    times_.layer1_ms = ms_since(t0);

    t0 = cv::getTickCount();
    if (gather) {
        uint64_t before = pdf_alpha_.count() + pdf_depth_.count();
        for (int v = 0; v < d.rows; ++v) {
            const float* as = alpha_samples_.ptr<float>(v);
            const float* ds = diff_samples_.ptr<float>(v);
            for (int u = 0; u < d.cols; ++u) {
                if (as[u] >= 0.0f) pdf_alpha_.add(as[u]);
                if (ds[u] >= 0.0f) pdf_depth_.add(ds[u]);
            }
        }
        pdf_alpha_.finalize();
        pdf_depth_.finalize();
        // A frame with an empty mask teaches nothing and does not count towards C.
        if (pdf_alpha_.count() + pdf_depth_.count() > before) ++warmup_done_;
    }
    times_.pdf_ms = ms_since(t0);

    t0 = cv::getTickCount();
    for (int l = 1; l < levels; ++l) {
        pull_layer(pyramid_[size_t(l - 1)], pyramid_[size_t(l)], params_.confidence_tolerance, boxes_[size_t(l - 1)],
                   !params_.whole_layers);
        boxes_[size_t(l)] = boxes_[size_t(l - 1)].parent();
    }
    times_.pull_ms = ms_since(t0);

    t0 = cv::getTickCount();
    const PushMode push_mode = (!correct && params_.warmup_fill_only) ? PushMode::kFill : params_.push_mode;
    // R13: a frame without correction publishes the fill-only push (the traditional pull-push:
    // measured depth kept, holes filled) while the state frame i+1 reads (d_pre, and through it
    // the warm-up's |d| samples) stays the configured push's. With every pair at confidence 1 the
    // blend push would publish one flat average of the figure for the whole warm-up.
    const bool fill_output = !correct && params_.warmup_output_fill && push_mode != PushMode::kFill;
    if (fill_output) {
        published_.resize(pyramid_.size());
        for (size_t l = 0; l < pyramid_.size(); ++l) {
            pyramid_[l].depth.copyTo(published_[l].depth);
            pyramid_[l].confidence.copyTo(published_[l].confidence);
        }
        for (int l = levels - 2; l >= 0; --l)
            push_layer(published_[size_t(l + 1)], published_[size_t(l)], PushMode::kFill, l == 0 ? mask : cv::Mat(),
                       0.0f, boxes_[size_t(l)], !params_.whole_layers);
    }
    for (int l = levels - 2; l >= 0; --l) {
        push_layer(pyramid_[size_t(l + 1)], pyramid_[size_t(l)], push_mode,
                   l == 0 ? mask : cv::Mat(), params_.push_keep_within_m, boxes_[size_t(l)],
                   !params_.whole_layers);
    }
    const PairLayer& shown = fill_output ? published_[0] : pyramid_[0];
    // The output: the pairs of the mask that hold a depth; 0 (confidence 1) everywhere else.
    for (int v = 0; v < d.rows; ++v) {
        float* od = const_cast<cv::Mat&>(out_depth).ptr<float>(v);
        float* oc = const_cast<cv::Mat&>(out_confidence).ptr<float>(v);
        const bool in_rows = !b.empty() && v >= b.y0 && v <= b.y1;
        const int u0 = in_rows ? b.x0 : d.cols, u1 = in_rows ? b.x1 + 1 : d.cols;
        std::fill(od, od + u0, 0.0f);
        std::fill(oc, oc + u0, 1.0f);
        std::fill(od + u1, od + d.cols, 0.0f);
        std::fill(oc + u1, oc + d.cols, 1.0f);
        const uint8_t* m = mask.ptr<uint8_t>(v);
        const float* sd = shown.depth.ptr<float>(v);
        const float* sc = shown.confidence.ptr<float>(v);
        for (int u = u0; u < u1; ++u) {
            const bool empty = m[u] == 0 || sd[u] <= 0.0f;  // a NaN is kept, as a copy would
            od[u] = empty ? 0.0f : sd[u];
            oc[u] = empty ? 1.0f : sc[u];
        }
    }
    // R14: line 17 and the blend push may carry a too-close pixel back out to d_pre or the
    // coarse average; the sensor bounds it at the prior (in the output and in the state).
    if (too_close_ > 0) {
        cv::Mat od = out_depth;
        bound_too_close(od, too_close_taken_, params_.too_close_depth_m);
    }
    times_.push_ms = ms_since(t0);

    // Frame i+1 reads colour and depth of frame i only where this mask is set (find_precursor),
    // so only the mask's box of them is kept.
    prev_color_.create(color.size(), color.type());
    prev_depth_.create(d.size(), CV_32F);
    const cv::Rect box = b.empty() ? cv::Rect() : cv::Rect(b.x0, b.y0, b.width(), b.height());
    if (!b.empty()) color(box).copyTo(prev_color_(box));
    mask.copyTo(prev_mask_);
    if (params_.recursive && fill_output) {
        state_depth_from(pyramid_[0], mask, prev_depth_);
        if (too_close_ > 0) bound_too_close(prev_depth_, too_close_taken_, params_.too_close_depth_m);
    } else if (!b.empty()) {
        (params_.recursive ? out_depth : d)(box).copyTo(prev_depth_(box));
    }
    ++frame_index_;
}

}  // namespace holo::tdf
