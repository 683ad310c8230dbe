#include "shared/bag/mcap_reader.hpp"
#include "shared/bag/detail/mcap_codec.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/ranges.h>

namespace holo::bag::mcap {

namespace {
constexpr uint64_t kFooterRecord = kRecordPrefix + kFooterContent;
constexpr uint64_t kMinFile = 8 + kRecordPrefix + 8 + kFooterRecord + 8;
}  // namespace

Result<Reader> Reader::open(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return make_error("bag: cannot open '{}': {}", path, std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        ::close(fd);
        return make_error("bag: cannot stat '{}': {}", path, std::strerror(errno));
    }
    Reader r;
    if (st.st_size > 0) {
        void* m = ::mmap(nullptr, st.st_size, PROT_READ, MAP_PRIVATE, fd, 0);
        if (m == MAP_FAILED) {
            ::close(fd);
            return make_error("bag: cannot map '{}': {}", path, std::strerror(errno));
        }
        r.map_ = m;
        r.map_size_ = st.st_size;
        r.data_ = ByteSpan(static_cast<const uint8_t*>(m), st.st_size);
    }
    ::close(fd);
    if (auto i = r.init(); !i) return make_error("{}: {}", path, i.error().message);
    return r;
}

Result<Reader> Reader::from_memory(ByteSpan bytes) {
    Reader r;
    r.data_ = bytes;
    if (auto i = r.init(); !i) return i.error();
    return r;
}

Reader::Reader(Reader&& o) noexcept { *this = std::move(o); }

Reader& Reader::operator=(Reader&& o) noexcept {
    if (this == &o) return *this;
    if (map_) ::munmap(map_, map_size_);
    data_ = o.data_;
    map_ = o.map_;
    map_size_ = o.map_size_;
    o.map_ = nullptr;
    o.data_ = {};
    header_ = std::move(o.header_);
    footer_ = o.footer_;
    data_end_ = o.data_end_;
    summary_ = std::move(o.summary_);
    chunk_buf_ = std::move(o.chunk_buf_);
    return *this;
}

Reader::~Reader() {
    if (map_) ::munmap(map_, map_size_);
}

Result<void> Reader::init() {
    if (data_.size() < kMinFile)
        return make_error("not an MCAP file: {} bytes is shorter than the smallest one", data_.size());
    if (!std::equal(kMagic.begin(), kMagic.end(), data_.begin()))
        return make_error("not an MCAP file: leading magic missing");
    RecordScanner sc(data_.subspan(8), 8);
    RawRecord rec;
    if (!sc.next(rec) || rec.op != Op::kHeader)
        return make_error("MCAP: the first record is not a Header");
    auto h = parse_header(rec.content);
    if (!h) return h.error();
    header_ = std::move(h.value());

    if (!std::equal(kMagic.begin(), kMagic.end(), data_.end() - 8))
        return make_error("MCAP: trailing magic missing: the file is truncated (a recording that "
                          "was killed?); `holo bag recover` rebuilds it");
    uint64_t footer_at = data_.size() - 8 - kFooterRecord;
    Cursor c(data_.subspan(footer_at, kRecordPrefix));
    if (c.u8() != static_cast<uint8_t>(Op::kFooter) || c.u64() != kFooterContent)
        return make_error("MCAP: no Footer record before the trailing magic");
    auto f = parse_footer(data_.subspan(footer_at + kRecordPrefix, kFooterContent));
    if (!f) return f.error();
    footer_ = f.value();
    data_end_ = footer_at;
    if (footer_.summary_start != 0) {
        if (footer_.summary_start < 8 || footer_.summary_start > footer_at)
            return make_error("MCAP: footer summary_start {} is outside the file", footer_.summary_start);
        data_end_ = footer_.summary_start;
        if (auto s = read_summary(); !s) return s;
    }
    if (!summary_.has_summary_section) {
        // No summary: learn schemas and channels from the data section.
        auto r = read_messages([](const Channel&, const MessageView&) { return true; });
        if (!r) return r;
    }
    return ok();
}

Result<void> Reader::read_summary() {
    uint64_t footer_at = data_.size() - 8 - kFooterRecord;
    if (footer_.summary_crc != 0) {
        uint64_t n = footer_at + kRecordPrefix + 16 - footer_.summary_start;
        uint32_t actual = crc32(data_.subspan(footer_.summary_start, n));
        if (actual != footer_.summary_crc)
            return make_error("MCAP: summary CRC mismatch: stored {:08x}, computed {:08x}",
                              footer_.summary_crc, actual);
    }
    summary_.has_summary_section = true;
    RecordScanner sc(data_.subspan(footer_.summary_start, footer_at - footer_.summary_start),
                     footer_.summary_start);
    RawRecord rec;
    while (sc.next(rec)) {
        switch (rec.op) {
            case Op::kSchema: {
                auto s = parse_schema(rec.content);
                if (!s) return s.error();
                if (auto a = add_schema(std::move(s.value())); !a) return a;
                break;
            }
            case Op::kChannel: {
                auto ch = parse_channel(rec.content);
                if (!ch) return ch.error();
                if (auto a = add_channel(std::move(ch.value())); !a) return a;
                break;
            }
            case Op::kChunkIndex: {
                auto x = parse_chunk_index(rec.content);
                if (!x) return x.error();
                summary_.chunk_indexes.push_back(std::move(x.value()));
                break;
            }
            case Op::kAttachmentIndex: {
                auto x = parse_attachment_index(rec.content);
                if (!x) return x.error();
                summary_.attachment_indexes.push_back(std::move(x.value()));
                break;
            }
            case Op::kMetadataIndex: {
                auto x = parse_metadata_index(rec.content);
                if (!x) return x.error();
                summary_.metadata_indexes.push_back(std::move(x.value()));
                break;
            }
            case Op::kStatistics: {
                auto x = parse_statistics(rec.content);
                if (!x) return x.error();
                summary_.statistics = std::move(x.value());
                break;
            }
            default: break;  // Summary Offsets and records of later spec versions
        }
    }
    if (sc.truncated()) return make_error("MCAP: a summary record runs past the footer");
    return ok();
}

Result<void> Reader::add_schema(Schema s) {
    if (s.id == 0) return ok();  // the spec: id 0 is invalid and ignored
    summary_.schemas.emplace(s.id, std::move(s));
    return ok();
}

Result<void> Reader::add_channel(Channel c) {
    summary_.channels.emplace(c.id, std::move(c));
    return ok();
}

Result<RawRecord> Reader::record_at(uint64_t offset, uint64_t length) const {
    if (offset > data_.size() || length > data_.size() - offset || length < kRecordPrefix)
        return make_error("MCAP: index points at bytes {}+{} outside the file ({} bytes)", offset,
                          length, data_.size());
    Cursor c(data_.subspan(offset, kRecordPrefix));
    RawRecord r;
    r.op = static_cast<Op>(c.u8());
    if (c.u64() != length - kRecordPrefix)
        return make_error("MCAP: index length {} disagrees with the record at {}", length, offset);
    r.content = data_.subspan(offset + kRecordPrefix, length - kRecordPrefix);
    r.offset = offset;
    return r;
}

Result<void> Reader::read_messages(const MessageFn& fn, uint64_t start_time) {
    RecordScanner sc(data_.subspan(8, data_end_ - 8), 8);
    RawRecord rec;
    bool stop = false;
    auto on_record = [&](const RawRecord& r) -> Result<void> {
        switch (r.op) {
            case Op::kSchema: {
                auto s = parse_schema(r.content);
                if (!s) return s.error();
                return add_schema(std::move(s.value()));
            }
            case Op::kChannel: {
                auto c = parse_channel(r.content);
                if (!c) return c.error();
                return add_channel(std::move(c.value()));
            }
            case Op::kMessage: {
                auto m = parse_message(r.content);
                if (!m) return m.error();
                auto it = summary_.channels.find(m->channel_id);
                if (it == summary_.channels.end())
                    return make_error("MCAP: message at {} is on channel {}, which no Channel "
                                      "record defined before it", r.offset, m->channel_id);
                if (m->log_time >= start_time && !fn(it->second, m.value())) stop = true;
                return ok();
            }
            default: return ok();
        }
    };
    while (!stop && sc.next(rec)) {
        if (rec.op == Op::kDataEnd) break;
        if (rec.op != Op::kChunk) {
            if (auto r = on_record(rec); !r) return r;
            continue;
        }
        auto ch = parse_chunk(rec.content);
        if (!ch) return ch.error();
        if (summary_.has_summary_section && ch->message_end_time < start_time) continue;
        if (auto d = decompress(ch->compression, ch->records, ch->uncompressed_size, chunk_buf_); !d)
            return make_error("MCAP: chunk at {}: {}", rec.offset, d.error().message);
        if (ch->uncompressed_crc != 0) {
            uint32_t actual = crc32(chunk_buf_);
            if (actual != ch->uncompressed_crc)
                return make_error("MCAP: chunk at {} CRC mismatch: stored {:08x}, computed {:08x}",
                                  rec.offset, ch->uncompressed_crc, actual);
        }
        RecordScanner inner(chunk_buf_);
        RawRecord irec;
        while (!stop && inner.next(irec))
            if (auto r = on_record(irec); !r) return r;
        if (inner.truncated())
            return make_error("MCAP: chunk at {}: a record runs past the chunk's end", rec.offset);
    }
    if (sc.truncated()) return make_error("MCAP: a data record at {} runs past the data section", sc.pos() + 8);
    return ok();
}

Result<std::vector<Attachment>> Reader::attachments() const {
    std::vector<Attachment> out;
    RecordScanner sc(data_.subspan(8, data_end_ - 8), 8);
    RawRecord rec;
    while (sc.next(rec) && rec.op != Op::kDataEnd) {
        if (rec.op != Op::kAttachment) continue;
        auto a = parse_attachment(rec.content);
        if (!a) return a.error();
        out.push_back(std::move(a.value()));
    }
    return out;
}

Result<std::vector<Metadata>> Reader::metadata() const {
    std::vector<Metadata> out;
    RecordScanner sc(data_.subspan(8, data_end_ - 8), 8);
    RawRecord rec;
    while (sc.next(rec) && rec.op != Op::kDataEnd) {
        if (rec.op != Op::kMetadata) continue;
        auto m = parse_metadata(rec.content);
        if (!m) return m.error();
        out.push_back(std::move(m.value()));
    }
    return out;
}

// The Statistics record against what one pass over the data section counted.
static Result<void> check_statistics(const Statistics& st, const Statistics& seen) {
    auto mismatch = [](std::string_view what, uint64_t stored, uint64_t found) {
        return make_error("MCAP: statistics say {} {}, the data section holds {}", stored, what, found);
    };
    if (st.message_count != seen.message_count) return mismatch("messages", st.message_count, seen.message_count);
    if (st.chunk_count != seen.chunk_count) return mismatch("chunks", st.chunk_count, seen.chunk_count);
    if (st.attachment_count != seen.attachment_count)
        return mismatch("attachments", st.attachment_count, seen.attachment_count);
    if (st.metadata_count != seen.metadata_count)
        return mismatch("metadata records", st.metadata_count, seen.metadata_count);
    if (!st.channel_message_counts.empty() && st.channel_message_counts != seen.channel_message_counts)
        return make_error("MCAP: statistics' per-channel message counts disagree with the data");
    return {};
}

Result<VerifyReport> Reader::verify() {
    VerifyReport rep;
    rep.summary = summary_.has_summary_section;
    rep.summary_crc = summary_.has_summary_section && footer_.summary_crc != 0;  // checked at open
    // One pass over the data section: CRC, counts, and where each chunk's messages sit.
    struct ChunkInfo {
        uint64_t length;
        std::map<uint64_t, std::pair<uint16_t, uint64_t>> messages;  // offset -> channel, log_time
    };
    std::map<uint64_t, ChunkInfo> chunks;
    Statistics seen;
    uint32_t crc = crc32(data_.first(8));
    bool data_end_found = false;
    RecordScanner sc(data_.subspan(8, data_end_ - 8), 8);
    RawRecord rec;
    while (sc.next(rec)) {
        if (rec.op == Op::kDataEnd) {
            auto stored = parse_data_end(rec.content);
            if (!stored) return stored.error();
            if (stored.value() != 0 && stored.value() != crc)
                return make_error("MCAP: data section CRC mismatch: stored {:08x}, computed {:08x}",
                                  stored.value(), crc);
            rep.data_crc = stored.value() != 0;
            data_end_found = true;
            break;
        }
        crc = crc32(data_.subspan(rec.offset, kRecordPrefix + rec.content.size()), crc);
        if (rec.op == Op::kAttachment) {
            auto a = parse_attachment(rec.content);  // checks the CRC when there is one
            if (!a) return a.error();
            ++seen.attachment_count;
            const uint8_t* tail = rec.content.data() + rec.content.size() - 4;  // the CRC field, LE
            if ((tail[0] | tail[1] | tail[2] | tail[3]) != 0) ++rep.attachment_crcs;
        } else if (rec.op == Op::kMetadata) {
            ++seen.metadata_count;
        } else if (rec.op == Op::kMessage) {
            auto m = parse_message(rec.content);
            if (!m) return m.error();
            ++seen.message_count;
            ++seen.channel_message_counts[m->channel_id];
        } else if (rec.op == Op::kChunk) {
            auto ch = parse_chunk(rec.content);
            if (!ch) return ch.error();
            if (auto d = decompress(ch->compression, ch->records, ch->uncompressed_size, chunk_buf_); !d)
                return make_error("MCAP: chunk at {}: {}", rec.offset, d.error().message);
            if (ch->uncompressed_crc != 0 && crc32(chunk_buf_) != ch->uncompressed_crc)
                return make_error("MCAP: chunk at {} CRC mismatch: stored {:08x}, computed {:08x}",
                                  rec.offset, ch->uncompressed_crc, crc32(chunk_buf_));
            if (ch->uncompressed_crc != 0) ++rep.chunk_crcs;
            ChunkInfo& info = chunks[rec.offset];
            info.length = kRecordPrefix + rec.content.size();
            ++seen.chunk_count;
            RecordScanner inner(chunk_buf_);
            RawRecord irec;
            while (inner.next(irec)) {
                if (irec.op != Op::kMessage) continue;
                auto m = parse_message(irec.content);
                if (!m) return m.error();
                if (m->log_time < ch->message_start_time || m->log_time > ch->message_end_time)
                    return make_error("MCAP: chunk at {} holds a message at {} outside its time "
                                      "range [{}, {}]", rec.offset, m->log_time,
                                      ch->message_start_time, ch->message_end_time);
                info.messages[irec.offset] = {m->channel_id, m->log_time};
                ++seen.message_count;
                ++seen.channel_message_counts[m->channel_id];
            }
            if (inner.truncated())
                return make_error("MCAP: chunk at {}: a record runs past the chunk's end", rec.offset);
        }
    }
    if (sc.truncated()) return make_error("MCAP: a data record runs past the data section");
    if (summary_.has_summary_section && !data_end_found)
        return make_error("MCAP: the data section does not end with a Data End record");

    rep.data_end = data_end_found;
    rep.chunks = seen.chunk_count;
    rep.attachments = seen.attachment_count;
    rep.messages = seen.message_count;
    if (const auto& st = summary_.statistics) {
        rep.statistics = true;
        if (auto c = check_statistics(*st, seen); !c) return c.error();
    }
    for (const ChunkIndex& ci : summary_.chunk_indexes) {
        auto it = chunks.find(ci.chunk_start_offset);
        if (it == chunks.end() || it->second.length != ci.chunk_length)
            return make_error("MCAP: chunk index points at {} (+{}) where no such chunk is",
                              ci.chunk_start_offset, ci.chunk_length);
        uint64_t index_start = ci.chunk_start_offset + ci.chunk_length;
        for (const auto& [channel, offset] : ci.message_index_offsets) {
            if (offset >= data_.size() || offset < index_start ||
                offset - index_start >= ci.message_index_length)
                return make_error("MCAP: message index offset {} lies outside the chunk's index "
                                  "block", offset);
            RecordScanner isc(data_.subspan(offset, std::min<uint64_t>(
                data_.size() - offset, index_start + ci.message_index_length - offset)), offset);
            RawRecord irec;
            if (!isc.next(irec) || irec.op != Op::kMessageIndex)
                return make_error("MCAP: no Message Index record at {}", offset);
            auto mi = parse_message_index(irec.content);
            if (!mi) return mi.error();
            if (mi->channel_id != channel)
                return make_error("MCAP: message index at {} is for channel {}, the chunk index "
                                  "says {}", offset, mi->channel_id, channel);
            rep.message_index_entries += mi->records.size();
            for (const auto& [t, o] : mi->records) {
                auto m = it->second.messages.find(o);
                if (m == it->second.messages.end() || m->second.first != channel || m->second.second != t)
                    return make_error("MCAP: message index entry (channel {}, time {}, offset {}) "
                                      "matches no message in the chunk at {}", channel, t, o,
                                      ci.chunk_start_offset);
            }
        }
    }
    if (summary_.has_summary_section && summary_.chunk_indexes.size() != chunks.size())
        return make_error("MCAP: {} chunk indexes for {} chunks", summary_.chunk_indexes.size(),
                          chunks.size());
    rep.chunk_indexes = summary_.chunk_indexes.size();
    rep.attachment_indexes = summary_.attachment_indexes.size();
    rep.metadata_indexes = summary_.metadata_indexes.size();
    for (const AttachmentIndex& ai : summary_.attachment_indexes) {
        auto r = record_at(ai.offset, ai.length);
        if (!r) return r.error();
        if (r->op != Op::kAttachment) return make_error("MCAP: attachment index points at a non-attachment");
        auto a = parse_attachment(r->content);
        if (!a) return a.error();
        if (a->name != ai.name || a->data.size() != ai.data_size)
            return make_error("MCAP: attachment index '{}' disagrees with the attachment '{}'",
                              ai.name, a->name);
    }
    for (const MetadataIndex& mi : summary_.metadata_indexes) {
        auto r = record_at(mi.offset, mi.length);
        if (!r) return r.error();
        if (r->op != Op::kMetadata) return make_error("MCAP: metadata index points at a non-metadata record");
        auto m = parse_metadata(r->content);
        if (!m) return m.error();
        if (m->name != mi.name) return make_error("MCAP: metadata index name '{}' != '{}'", mi.name, m->name);
    }
    return rep;
}

std::string VerifyReport::checked() const {
    std::vector<std::string> parts;
    if (data_crc) parts.push_back("data section CRC");
    if (summary_crc) parts.push_back("summary CRC");
    if (chunk_crcs) parts.push_back(fmt::format("{} of {} chunk CRCs", chunk_crcs, chunks));
    if (attachment_crcs)
        parts.push_back(fmt::format("{} of {} attachment CRCs", attachment_crcs, attachments));
    parts.push_back(fmt::format("{} chunks decompressed, {} messages parsed", chunks, messages));
    if (summary)
        parts.push_back(fmt::format("{} chunk indexes, {} message index entries, {} attachment "
                                    "indexes, {} metadata indexes", chunk_indexes,
                                    message_index_entries, attachment_indexes, metadata_indexes));
    if (statistics) parts.push_back("statistics");
    return fmt::format("{}", fmt::join(parts, "; "));
}

std::string VerifyReport::not_checked() const {
    std::vector<std::string> parts;
    if (!data_end) parts.push_back("no data section CRC (no Data End record)");
    else if (!data_crc) parts.push_back("no data section CRC (Data End holds 0)");
    if (!summary) parts.push_back("no summary section (no summary CRC, no indexes, no statistics)");
    else {
        if (!summary_crc) parts.push_back("no summary CRC (the footer holds 0)");
        if (!statistics) parts.push_back("no statistics record");
    }
    if (chunk_crcs < chunks)
        parts.push_back(fmt::format("{} of {} chunks without a CRC (their records were "
                                    "parsed, not checksummed)", chunks - chunk_crcs, chunks));
    if (attachment_crcs < attachments)
        parts.push_back(fmt::format("{} of {} attachments without a CRC", attachments - attachment_crcs,
                                    attachments));
    return fmt::format("{}", fmt::join(parts, "; "));
}

}  // namespace holo::bag::mcap
