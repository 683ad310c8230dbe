#include "shared/bag/recover.hpp"
#include "shared/bag/detail/mcap_codec.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>

namespace holo::bag {

using namespace mcap;

namespace {

/// A read-only mapping that unmaps itself.
struct Mapped {
    void* p = nullptr;
    size_t n = 0;
    ~Mapped() {
        if (p) ::munmap(p, n);
    }
    ByteSpan bytes() const { return ByteSpan(static_cast<const uint8_t*>(p), n); }
};

Result<void> map_file(const std::string& path, Mapped& m) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return make_error("recover: cannot open '{}': {}", path, std::strerror(errno));
    struct stat st {};
    ::fstat(fd, &st);
    m.n = static_cast<size_t>(st.st_size);
    if (m.n > 0) {
        m.p = ::mmap(nullptr, m.n, PROT_READ, MAP_PRIVATE, fd, 0);
        if (m.p == MAP_FAILED) {
            m.p = nullptr;
            ::close(fd);
            return make_error("recover: cannot map '{}': {}", path, std::strerror(errno));
        }
    }
    ::close(fd);
    return ok();
}

}  // namespace

Result<RecoverReport> recover(const std::string& in, const std::string& out,
                              std::optional<Compression> compression) {
    Mapped file;
    if (auto r = map_file(in, file); !r) return r.error();
    ByteSpan data = file.bytes();
    if (data.size() < 8 || !std::equal(kMagic.begin(), kMagic.end(), data.begin()))
        return make_error("recover: '{}' does not start with the MCAP magic", in);
    RecordScanner sc(data.subspan(8), 8);
    RawRecord rec;
    if (!sc.next(rec) || rec.op != Op::kHeader)
        return make_error("recover: '{}' has no Header record after the magic", in);
    auto header = parse_header(rec.content);
    if (!header) return header.error();

    // The output's compression must be known before its first chunk: take the input's first.
    if (!compression) {
        RecordScanner peek = sc;
        RawRecord p;
        compression = Compression::kZstd;
        while (peek.next(p)) {
            if (p.op != Op::kChunk) continue;
            if (auto ch = parse_chunk(p.content)) {
                if (auto c = parse_compression(ch->compression)) compression = c.value();
            }
            break;
        }
    }
    WriterOptions opt;
    opt.compression = *compression;
    opt.profile = header->profile;
    opt.library = header->library.empty() ? "holo-bag recover" : header->library;
    auto writer = Writer::create(out, opt);
    if (!writer) return writer.error();
    Writer& w = *writer.value();

    RecoverReport rep;
    std::set<uint16_t> schemas, channels;
    Bytes chunk;
    auto keep = [&](const RawRecord& r) -> Result<void> {
        switch (r.op) {
            case Op::kSchema: {
                auto s = parse_schema(r.content);
                if (!s) return s.error();
                if (s->id != 0 && schemas.insert(s->id).second)
                    if (auto a = w.add_schema(std::move(s.value())); !a) return a.error();
                return ok();
            }
            case Op::kChannel: {
                auto c = parse_channel(r.content);
                if (!c) return c.error();
                if (channels.insert(c->id).second)
                    if (auto a = w.add_channel(std::move(c.value())); !a) return a.error();
                return ok();
            }
            case Op::kMessage: {
                auto m = parse_message(r.content);
                if (!m) return m.error();
                if (!channels.count(m->channel_id))
                    return make_error("message on undefined channel {}", m->channel_id);
                ++rep.messages;
                return w.write(m.value());
            }
            default: return ok();
        }
    };

    while (sc.next(rec)) {
        rep.bytes_scanned = sc.pos() + 8;
        if (rec.op == Op::kDataEnd) {
            rep.had_data_end = true;
            break;
        }
        if (rec.op == Op::kChunk) {
            auto ch = parse_chunk(rec.content);
            bool good = ch.ok() &&
                        decompress(ch->compression, ch->records, ch->uncompressed_size, chunk).ok() &&
                        (ch->uncompressed_crc == 0 || crc32(chunk) == ch->uncompressed_crc);
            if (!good) {
                ++rep.chunks_dropped;
                continue;
            }
            RecordScanner inner(chunk);
            RawRecord irec;
            while (inner.next(irec))
                if (auto k = keep(irec); !k) return make_error("recover: chunk at {}: {}", rec.offset, k.error().message);
            ++rep.chunks_kept;
            // Chunks are rewritten one for one so the output's chunk boundaries follow the input's.
            if (auto f = w.flush_chunk(); !f) return f.error();
        } else if (rec.op == Op::kAttachment) {
            auto a = parse_attachment(rec.content);
            if (!a) {
                rep.stop_reason = a.error().message;
                break;
            }
            if (auto r = w.attach(a.value()); !r) return r.error();
            ++rep.attachments;
        } else if (rec.op == Op::kMetadata) {
            auto m = parse_metadata(rec.content);
            if (!m) {
                rep.stop_reason = m.error().message;
                break;
            }
            if (auto r = w.add_metadata(m.value()); !r) return r.error();
            ++rep.metadata;
        } else if (auto k = keep(rec); !k) {
            rep.stop_reason = k.error().message;
            break;
        }
    }
    if (sc.truncated() && rep.stop_reason.empty())
        rep.stop_reason = fmt::format("record at byte {} is cut off", sc.pos() + 8);
    if (rep.bytes_scanned == 0) rep.bytes_scanned = sc.pos() + 8;
    rep.bytes_dropped = rep.had_data_end ? 0 : data.size() - rep.bytes_scanned;
    if (auto c = w.close(); !c) return c.error();
    return rep;
}

}  // namespace holo::bag
