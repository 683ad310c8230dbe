#include "shared/bag/mcap_writer.hpp"
#include "shared/bag/detail/mcap_codec.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace holo::bag::mcap {

Result<std::unique_ptr<Writer>> Writer::create(const std::string& path, WriterOptions options) {
    int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return make_error("bag: cannot create '{}': {}", path, std::strerror(errno));
    std::unique_ptr<Writer> w(new Writer(fd, std::move(options)));
    Bytes b(kMagic.begin(), kMagic.end());
    RecordWriter(b).header(Header{w->opt_.profile, w->opt_.library});
    if (auto r = w->write_bytes(b); !r) return r.error();
    if (w->opt_.background) w->thread_ = std::thread([p = w.get()] { p->worker(); });
    return w;
}

Writer::Writer(int fd, WriterOptions options) : fd_(fd), opt_(std::move(options)) {
    if (opt_.max_pending_chunks == 0) opt_.max_pending_chunks = 1;
    chunk_.reserve(opt_.chunk_size + (1u << 20));
}

Writer::~Writer() {
    if (!closed_) (void)close();
    if (thread_.joinable()) {  // close() failed before joining
        {
            std::lock_guard<std::mutex> l(mu_);
            stop_ = true;
        }
        work_cv_.notify_all();
        thread_.join();
    }
    if (fd_ >= 0) ::close(fd_);
}

Statistics Writer::statistics() const {
    Statistics s = stats_;
    s.chunk_count = chunks_written_.load();
    return s;
}

Result<void> Writer::sticky_error() const {
    std::lock_guard<std::mutex> l(mu_);
    return make_error("bag: an earlier write failed ({}); the file ends there (`holo bag recover` "
                      "keeps what was written before)", error_);
}

Result<void> Writer::write_bytes(ByteSpan b, bool data_section) {
    if (failed_) return sticky_error();
    size_t done = 0;
    while (done < b.size()) {
        ssize_t n = ::write(fd_, b.data() + done, b.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            auto e = make_error("bag: write failed after {} bytes: {}", offset_ + done,
                                std::strerror(errno));
            {
                std::lock_guard<std::mutex> l(mu_);
                error_ = e.message;
            }
            failed_ = true;
            return e;
        }
        done += static_cast<size_t>(n);
    }
    if (data_section) data_crc_ = crc32(b, data_crc_);
    offset_ += b.size();
    return ok();
}

Result<void> Writer::submit(Job job) {
    if (failed_) return sticky_error();
    if (!thread_.joinable()) {
        run(job);
        return failed_ ? sticky_error() : ok();
    }
    std::unique_lock<std::mutex> l(mu_);
    if (job.kind == Job::kChunk) {
        // Backpressure: memory stays bounded, and a writer in lockstep slows its producers down
        // instead of queueing without end.
        done_cv_.wait(l, [&] { return queued_chunks_ < opt_.max_pending_chunks || failed_; });
        ++queued_chunks_;
    }
    queue_.push_back(std::move(job));
    l.unlock();
    work_cv_.notify_one();
    return ok();
}

void Writer::worker() {
    std::unique_lock<std::mutex> l(mu_);
    for (;;) {
        work_cv_.wait(l, [&] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stop_ and drained
        Job job = std::move(queue_.front());
        queue_.pop_front();
        l.unlock();
        run(job);
        l.lock();
        if (job.kind == Job::kChunk) {
            --queued_chunks_;
            job.bytes.clear();
            spare_.push_back(std::move(job.bytes));
        }
        done_cv_.notify_all();
    }
}

void Writer::run(Job& job) {
    if (failed_) return;
    switch (job.kind) {
        case Job::kRecord:
            (void)write_bytes(job.bytes);
            break;
        case Job::kAttachment:
            job.attachment.offset = offset_;
            job.attachment.length = job.bytes.size();
            if (write_bytes(job.bytes)) attachment_indexes_.push_back(std::move(job.attachment));
            break;
        case Job::kMetadata:
            job.metadata.offset = offset_;
            job.metadata.length = job.bytes.size();
            if (write_bytes(job.bytes)) metadata_indexes_.push_back(std::move(job.metadata));
            break;
        case Job::kChunk:
            write_chunk(job);
            break;
    }
}

Result<uint16_t> Writer::add_schema(Schema schema) {
    if (schema.id == 0) schema.id = next_schema_;
    if (schema.id >= next_schema_) next_schema_ = static_cast<uint16_t>(schema.id + 1);
    Job job;
    RecordWriter(job.bytes).schema(schema);
    if (auto r = submit(std::move(job)); !r) return r.error();
    uint16_t id = schema.id;
    if (schemas_.emplace(id, std::move(schema)).second) ++stats_.schema_count;
    return id;
}

Result<uint16_t> Writer::add_channel(Channel channel) {
    if (channel.id == 0) channel.id = next_channel_;
    if (channel.id >= next_channel_) next_channel_ = static_cast<uint16_t>(channel.id + 1);
    Job job;
    RecordWriter(job.bytes).channel(channel);
    if (auto r = submit(std::move(job)); !r) return r.error();
    uint16_t id = channel.id;
    if (channels_.emplace(id, std::move(channel)).second) ++stats_.channel_count;
    return id;
}

Result<void> Writer::write(const MessageView& m) {
    if (closed_) return make_error("bag: write after close");
    if (failed_) return sticky_error();
    if (!channels_.count(m.channel_id))
        return make_error("bag: message on channel {} that was never added", m.channel_id);
    if (chunk_msg_index_.empty()) chunk_start_ = chunk_end_ = m.log_time;
    chunk_start_ = std::min(chunk_start_, m.log_time);
    chunk_end_ = std::max(chunk_end_, m.log_time);
    auto& idx = chunk_msg_index_[m.channel_id];
    idx.channel_id = m.channel_id;
    idx.records.emplace_back(m.log_time, chunk_.size());
    RecordWriter(chunk_).message(m);

    if (stats_.message_count == 0) stats_.message_start_time = stats_.message_end_time = m.log_time;
    stats_.message_start_time = std::min(stats_.message_start_time, m.log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, m.log_time);
    ++stats_.message_count;
    ++stats_.channel_message_counts[m.channel_id];

    if (chunk_.size() >= opt_.chunk_size) return flush_chunk();
    return ok();
}

Result<void> Writer::flush_chunk() {
    if (chunk_.empty()) return ok();
    Job job;
    job.kind = Job::kChunk;
    job.bytes = std::move(chunk_);
    job.index = std::move(chunk_msg_index_);
    job.start = chunk_start_;
    job.end = chunk_end_;
    chunk_msg_index_.clear();
    {
        std::lock_guard<std::mutex> l(mu_);
        if (!spare_.empty()) {
            chunk_ = std::move(spare_.back());
            spare_.pop_back();
        }
    }
    chunk_.clear();
    chunk_.reserve(opt_.chunk_size + (1u << 20));
    return submit(std::move(job));
}

void Writer::write_chunk(Job& job) {
    packed_.clear();
    if (auto r = compress(opt_.compression, job.bytes, packed_, opt_.level); !r) {
        {
            std::lock_guard<std::mutex> l(mu_);
            error_ = r.error().message;
        }
        failed_ = true;
        return;
    }
    std::string_view comp = compression_name(opt_.compression);

    // The chunk record is written as a small header plus the compressed bytes, so the (large)
    // compressed buffer is never copied into a record buffer.
    scratch_.clear();
    RecordWriter h(scratch_);
    h.u8(static_cast<uint8_t>(Op::kChunk));
    h.u64(8 + 8 + 8 + 4 + 4 + comp.size() + 8 + packed_.size());
    h.u64(job.start);
    h.u64(job.end);
    h.u64(job.bytes.size());
    h.u32(crc32(job.bytes));
    h.str(comp);
    h.u64(packed_.size());

    ChunkIndex ci;
    ci.message_start_time = job.start;
    ci.message_end_time = job.end;
    ci.chunk_start_offset = offset_;
    ci.chunk_length = scratch_.size() + packed_.size();
    ci.compression = std::string(comp);
    ci.compressed_size = packed_.size();
    ci.uncompressed_size = job.bytes.size();
    if (!write_bytes(scratch_) || !write_bytes(packed_)) return;

    scratch_.clear();
    uint64_t index_start = offset_;
    for (const auto& [id, idx] : job.index) {
        ci.message_index_offsets[id] = index_start + scratch_.size();
        RecordWriter(scratch_).message_index(idx);
    }
    ci.message_index_length = scratch_.size();
    if (!write_bytes(scratch_)) return;
    if (opt_.fsync_chunks) ::fdatasync(fd_);
    chunk_indexes_.push_back(std::move(ci));
    ++chunks_written_;
}

Result<void> Writer::attach(const Attachment& a) {
    Job job;
    job.kind = Job::kAttachment;
    RecordWriter(job.bytes).attachment(a);
    job.attachment = AttachmentIndex{0, 0, a.log_time, a.create_time, a.data.size(), a.name,
                                     a.content_type};
    if (auto r = submit(std::move(job)); !r) return r;
    ++stats_.attachment_count;
    return ok();
}

Result<void> Writer::add_metadata(const Metadata& m) {
    Job job;
    job.kind = Job::kMetadata;
    RecordWriter(job.bytes).metadata(m);
    job.metadata = MetadataIndex{0, 0, m.name};
    if (auto r = submit(std::move(job)); !r) return r;
    ++stats_.metadata_count;
    return ok();
}

Result<void> Writer::close() {
    if (closed_) return ok();
    Result<void> last = flush_chunk();
    closed_ = true;
    if (thread_.joinable()) {
        {
            std::lock_guard<std::mutex> l(mu_);
            stop_ = true;
        }
        work_cv_.notify_all();
        thread_.join();  // every queued job is written; the worker's state is ours now
    }
    if (!last) return last;
    if (failed_) return sticky_error();
    stats_.chunk_count = chunks_written_.load();
    Bytes b;
    RecordWriter(b).data_end(data_crc_);
    if (auto r = write_bytes(b, false); !r) return r;

    // Summary: records grouped by opcode, each group located by a Summary Offset record.
    uint64_t summary_start = offset_;
    Bytes s;
    RecordWriter w(s);
    std::vector<SummaryOffset> groups;
    auto group = [&](Op op, auto&& body) {
        size_t at = s.size();
        body();
        if (s.size() > at)
            groups.push_back({static_cast<uint8_t>(op), summary_start + at, s.size() - at});
    };
    group(Op::kSchema, [&] { for (auto& [id, x] : schemas_) w.schema(x); });
    group(Op::kChannel, [&] { for (auto& [id, x] : channels_) w.channel(x); });
    group(Op::kChunkIndex, [&] { for (auto& x : chunk_indexes_) w.chunk_index(x); });
    group(Op::kAttachmentIndex, [&] { for (auto& x : attachment_indexes_) w.attachment_index(x); });
    group(Op::kMetadataIndex, [&] { for (auto& x : metadata_indexes_) w.metadata_index(x); });
    group(Op::kStatistics, [&] { w.statistics(stats_); });
    uint64_t summary_offset_start = summary_start + s.size();
    for (const auto& g : groups) w.summary_offset(g);

    Footer f{summary_start, summary_offset_start, 0};
    // The summary CRC runs from the summary's first byte through the footer's
    // summary_offset_start field.
    size_t footer_at = s.size();
    w.footer(f);
    f.summary_crc = crc32(ByteSpan(s).first(footer_at + kRecordPrefix + 16));
    for (int i = 0; i < 4; ++i)
        s[footer_at + kRecordPrefix + 16 + i] = static_cast<uint8_t>(f.summary_crc >> (8 * i));
    s.insert(s.end(), kMagic.begin(), kMagic.end());
    if (auto r = write_bytes(s, false); !r) return r;
    if (::fsync(fd_) != 0 && errno != EINVAL)
        return make_error("bag: fsync failed: {}", std::strerror(errno));
    return ok();
}

}  // namespace holo::bag::mcap
