// Chunk compression: lz4 frames and zstd frames, as MCAP's "lz4" and "zstd" chunk compressions
// are defined.
#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <memory>

#include "shared/bag/detail/mcap_codec.hpp"

namespace holo::bag::mcap {

Result<void> compress(Compression comp, ByteSpan in, Bytes& out, int level) {
    size_t at = out.size();
    switch (comp) {
        case Compression::kNone:
            out.insert(out.end(), in.begin(), in.end());
            return ok();
        case Compression::kLz4: {
            LZ4F_preferences_t prefs{};
            prefs.frameInfo.blockSizeID = LZ4F_max4MB;
            prefs.frameInfo.contentSize = in.size();
            prefs.compressionLevel = level;
            out.resize(at + LZ4F_compressFrameBound(in.size(), &prefs));
            size_t n = LZ4F_compressFrame(out.data() + at, out.size() - at, in.data(), in.size(),
                                          &prefs);
            if (LZ4F_isError(n)) {
                out.resize(at);
                return make_error("lz4: {}", LZ4F_getErrorName(n));
            }
            out.resize(at + n);
            return ok();
        }
        case Compression::kZstd: {
            // One context per thread: creating one per chunk costs more than compressing a small chunk.
            thread_local std::unique_ptr<ZSTD_CCtx, size_t (*)(ZSTD_CCtx*)> cctx(ZSTD_createCCtx(),
                                                                                 ZSTD_freeCCtx);
            out.resize(at + ZSTD_compressBound(in.size()));
            size_t n = ZSTD_compressCCtx(cctx.get(), out.data() + at, out.size() - at, in.data(),
                                         in.size(), level == 0 ? 1 : level);
            if (ZSTD_isError(n)) {
                out.resize(at);
                return make_error("zstd: {}", ZSTD_getErrorName(n));
            }
            out.resize(at + n);
            return ok();
        }
    }
    return make_error("compress: unknown compression");
}

namespace {
/// First output allocation for a chunk: the declared size, unless that is implausibly large for
/// the compressed bytes; then the buffer grows as data actually comes out. A hostile size field
/// therefore costs memory only in proportion to what really decompresses.
size_t initial_capacity(uint64_t declared, size_t compressed) {
    return static_cast<size_t>(std::min<uint64_t>(declared, std::max<uint64_t>(uint64_t{compressed} * 16, 1u << 20)));
}
bool grow(Bytes& out, uint64_t declared) {
    if (out.size() >= declared) return false;
    out.resize(static_cast<size_t>(std::min<uint64_t>(declared, uint64_t{out.size()} * 2 + 4096)));
    return true;
}
}  // namespace

Result<void> decompress(std::string_view compression, ByteSpan in, uint64_t uncompressed_size,
                        Bytes& out) {
    constexpr uint64_t kMaxChunk = uint64_t{1} << 32;
    if (uncompressed_size > kMaxChunk)
        return make_error("mcap: chunk uncompressed_size {} exceeds the {} byte limit",
                          uncompressed_size, kMaxChunk);
    if (compression.empty()) {
        if (in.size() != uncompressed_size)
            return make_error("mcap: uncompressed chunk holds {} bytes, header says {}", in.size(),
                              uncompressed_size);
        out.assign(in.begin(), in.end());
        return ok();
    }
    out.resize(initial_capacity(uncompressed_size, in.size()));
    size_t produced = 0;
    if (compression == "zstd") {
        unsigned long long content = ZSTD_getFrameContentSize(in.data(), in.size());
        if (content != ZSTD_CONTENTSIZE_UNKNOWN && content != ZSTD_CONTENTSIZE_ERROR &&
            content != uncompressed_size)
            return make_error("zstd: frame holds {} bytes, chunk header says {}", content,
                              uncompressed_size);
        thread_local std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> dctx(ZSTD_createDCtx(),
                                                                             ZSTD_freeDCtx);
        ZSTD_DCtx_reset(dctx.get(), ZSTD_reset_session_only);
        ZSTD_inBuffer ib{in.data(), in.size(), 0};
        for (;;) {
            ZSTD_outBuffer ob{out.data(), out.size(), produced};
            size_t in_before = ib.pos, out_before = produced;
            size_t r = ZSTD_decompressStream(dctx.get(), &ob, &ib);
            produced = ob.pos;
            if (ZSTD_isError(r)) return make_error("zstd: {}", ZSTD_getErrorName(r));
            if (r == 0) break;  // frame complete
            if (ib.pos == in_before && produced == out_before && produced < out.size())
                return make_error("zstd: decoder made no progress (corrupt frame)");
            if (produced == out.size()) {
                if (!grow(out, uncompressed_size))
                    return make_error("zstd: chunk decompresses to more than {} bytes", uncompressed_size);
            } else if (ib.pos == ib.size) {
                return make_error("zstd: frame is truncated");
            }
        }
    } else if (compression == "lz4") {
        LZ4F_dctx* raw = nullptr;
        if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION)))
            return make_error("lz4: cannot create a decompression context");
        std::unique_ptr<LZ4F_dctx, size_t (*)(LZ4F_dctx*)> dctx(raw, LZ4F_freeDecompressionContext);
        size_t src_at = 0;
        for (;;) {
            size_t src_n = in.size() - src_at, dst_n = out.size() - produced;
            size_t hint = LZ4F_decompress(dctx.get(), out.data() + produced, &dst_n,
                                          in.data() + src_at, &src_n, nullptr);
            if (LZ4F_isError(hint)) return make_error("lz4: {}", LZ4F_getErrorName(hint));
            src_at += src_n;
            produced += dst_n;
            if (hint == 0) break;  // frame complete
            if (src_n == 0 && dst_n == 0 && produced < out.size())
                return make_error("lz4: decoder made no progress (corrupt frame)");
            if (produced == out.size()) {
                if (!grow(out, uncompressed_size))
                    return make_error("lz4: chunk decompresses to more than {} bytes", uncompressed_size);
            } else if (src_at == in.size()) {
                return make_error("lz4: frame is truncated");
            }
        }
    } else {
        return make_error("mcap: unsupported chunk compression '{}' (supported: '', lz4, zstd)",
                          compression);
    }
    if (produced != uncompressed_size)
        return make_error("{}: decompressed {} bytes, chunk header says {}", compression, produced,
                          uncompressed_size);
    out.resize(produced);
    return ok();
}

}  // namespace holo::bag::mcap
