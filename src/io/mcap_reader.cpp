#include "twistmocap/io/mcap_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <lz4frame.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include "mcap_format.hpp"
#include "twistmocap/io/error.hpp"

namespace twistmocap::io {

using mcap::Op;

namespace {

/// The file, mapped read-only (a recording can be larger than we want to copy).
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw InputError(path, std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const int err = errno;
      ::close(fd);
      throw InputError(path, std::strerror(err));
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        const int err = errno;
        ::close(fd);
        throw InputError(path, std::strerror(err));
      }
      data_ = static_cast<const std::byte*>(p);
    }
    ::close(fd);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile() {
    if (data_) ::munmap(const_cast<std::byte*>(data_), size_);
  }
  std::span<const std::byte> bytes() const { return {data_, size_}; }

 private:
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

struct Record {
  Op op;
  std::uint64_t offset;  // of the opcode, in its container
  std::span<const std::byte> content;
};

/// Splits a byte range into records. next() is false at the end or at a record that does not
/// fit (a cut file); cut() tells the two apart.
class Records {
 public:
  explicit Records(std::span<const std::byte> b) : b_(b) {}
  bool next(Record& r) {
    if (pos_ == b_.size()) return false;
    if (b_.size() - pos_ < mcap::kRecordPrefix) return cut_ = true, false;
    std::uint64_t len = 0;
    std::memcpy(&len, b_.data() + pos_ + 1, 8);
    if (len > b_.size() - pos_ - mcap::kRecordPrefix) return cut_ = true, false;
    r.op = static_cast<Op>(std::to_integer<std::uint8_t>(b_[pos_]));
    r.offset = pos_;
    r.content = b_.subspan(pos_ + mcap::kRecordPrefix, static_cast<std::size_t>(len));
    pos_ += mcap::kRecordPrefix + static_cast<std::size_t>(len);
    return true;
  }
  bool cut() const { return cut_; }
  std::size_t pos() const { return pos_; }

 private:
  std::span<const std::byte> b_;
  std::size_t pos_ = 0;
  bool cut_ = false;
};

std::map<std::string, std::string> read_string_map(mcap::In& in) {
  std::map<std::string, std::string> m;
  mcap::In block = in.block();
  while (block.ok() && !block.at_end()) {
    std::string k = block.str();
    std::string v = block.str();
    if (block.ok()) m[std::move(k)] = std::move(v);
  }
  if (!block.ok()) in.bytes(~std::uint64_t{0});  // poison: the caller reports a malformed record
  return m;
}

}  // namespace

constexpr std::uint64_t kMaxChunkSize = std::uint64_t{1} << 32;

struct McapReader::Impl {
  std::string path;
  std::unique_ptr<MappedFile> file;
  std::string profile, library;
  std::map<std::uint16_t, McapSchema> schemas;
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMetadata> metadata;
  std::vector<McapAttachment> attachments;
  bool truncated = false;
  std::string truncation_reason;
  std::uint64_t message_count = 0;
  /// Message records and chunks of the data section, in file order (chunks are decompressed
  /// again when messages are read: the mapping stays the only copy of the file).
  std::vector<Record> data_records;

  [[noreturn]] void malformed(const char* what, std::uint64_t at) const {
    throw InputError(path, std::string("malformed ") + what + " record at byte " + std::to_string(at));
  }

  /// Room for more output once `out_at` has filled `buf`: doubles it (from 64 KiB), never past `size`.
  static void grow(std::vector<std::byte>& buf, std::size_t out_at, std::uint64_t size) {
    if (out_at < buf.size() || buf.size() >= size) return;
    buf.resize(static_cast<std::size_t>(std::min<std::uint64_t>(size, std::max<std::size_t>(2 * buf.size(), 1u << 16))));
  }

  /// The uncompressed records of a chunk record; checks its CRC.
  void chunk_records(const Record& r, std::vector<std::byte>& buf, std::span<const std::byte>& records) const {
    mcap::In in(r.content);
    in.u64();  // message start time
    in.u64();  // message end time
    const std::uint64_t size = in.u64();
    const std::uint32_t crc = in.u32();
    const std::string compression = in.str();
    const auto stored = in.bytes(in.u64());
    if (!in.ok()) malformed("Chunk", r.offset);
    // A corrupt size must not become a huge allocation: chunks are megabytes, never gigabytes.
    if (size > kMaxChunkSize)
      throw InputError(path, "chunk at byte " + std::to_string(r.offset) + " claims " + std::to_string(size) +
                                 " bytes uncompressed (corrupt size)");
    if (compression.empty()) {
      if (stored.size() != size) malformed("Chunk", r.offset);
      records = stored;
    } else if (compression == mcap::kZstd) {
      const unsigned long long framed = ZSTD_getFrameContentSize(stored.data(), stored.size());
      if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != size)
        throw InputError(path, "zstd chunk at byte " + std::to_string(r.offset) + " does not decompress to its size");
      // Streamed into a buffer that grows with the output (up to the claimed size): a corrupt
      // size or frame header in a small file must not become a gigabyte allocation up front.
      buf.clear();
      ZSTD_DCtx* dctx = ZSTD_createDCtx();
      ZSTD_inBuffer zin{stored.data(), stored.size(), 0};
      std::size_t out_at = 0, n = 1;
      for (;;) {
        grow(buf, out_at, size);
        ZSTD_outBuffer zout{buf.data(), buf.size(), out_at};
        const std::size_t in_before = zin.pos;
        n = ZSTD_decompressStream(dctx, &zout, &zin);
        const bool progress = zout.pos != out_at || zin.pos != in_before;
        out_at = zout.pos;
        if (ZSTD_isError(n) || (n == 0 && zin.pos == zin.size) || !progress) break;
      }
      ZSTD_freeDCtx(dctx);
      if (ZSTD_isError(n) || n != 0 || out_at != size)
        throw InputError(path, "zstd chunk at byte " + std::to_string(r.offset) + " does not decompress" +
                                   (ZSTD_isError(n) ? std::string(": ") + ZSTD_getErrorName(n) : ""));
      records = buf;
    } else if (compression == mcap::kLz4) {
      buf.clear();  // grows with the output, as for zstd
      LZ4F_dctx* dctx = nullptr;
      LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION);
      std::size_t out_at = 0, in_at = 0;
      std::size_t hint = 1;
      while (hint != 0 && in_at < stored.size()) {
        grow(buf, out_at, size);
        std::size_t out_n = buf.size() - out_at, in_n = stored.size() - in_at;
        hint = LZ4F_decompress(dctx, buf.data() + out_at, &out_n, stored.data() + in_at, &in_n, nullptr);
        if (LZ4F_isError(hint)) break;
        out_at += out_n;
        in_at += in_n;
        if (out_n == 0 && in_n == 0) break;  // no progress: output full or input corrupt
      }
      LZ4F_freeDecompressionContext(dctx);
      if (LZ4F_isError(hint) || hint != 0 || out_at != size)
        throw InputError(path, "lz4 chunk at byte " + std::to_string(r.offset) + " does not decompress");
      records = buf;
    } else {
      throw InputError(path, "unknown compression '" + compression + "' in chunk at byte " + std::to_string(r.offset));
    }
    if (crc != 0 && mcap::crc32(records) != crc)
      throw InputError(path, "CRC mismatch in chunk at byte " + std::to_string(r.offset));
  }

  void read_schema(const Record& r) {
    mcap::In in(r.content);
    const std::uint16_t id = in.u16();
    McapSchema s;
    s.name = in.str();
    s.encoding = in.str();
    s.data = in.str();
    if (!in.ok()) malformed("Schema", r.offset);
    if (id != 0) schemas[id] = std::move(s);  // id 0 is "no schema"
  }

  void read_channel(const Record& r) {
    mcap::In in(r.content);
    const std::uint16_t id = in.u16();
    McapChannel c;
    c.schema_id = in.u16();
    c.topic = in.str();
    c.message_encoding = in.str();
    c.metadata = read_string_map(in);
    if (!in.ok()) malformed("Channel", r.offset);
    channels[id] = std::move(c);
  }

  static bool parse_message(const Record& r, McapMessage& m) {
    mcap::In in(r.content);
    m.channel_id = in.u16();
    m.sequence = in.u32();
    m.log_time_ns = in.u64();
    m.publish_time_ns = in.u64();
    m.data = in.rest();
    return in.ok();
  }

  /// The records a chunk may hold: schemas, channels, messages (others are skipped, as the
  /// spec asks of unknown records).
  void scan_chunk(const Record& chunk) {
    std::vector<std::byte> buf;
    std::span<const std::byte> records;
    chunk_records(chunk, buf, records);
    Records rs(records);
    Record r{};
    McapMessage m;
    while (rs.next(r)) {
      if (r.op == Op::Schema) read_schema(r);
      if (r.op == Op::Channel) read_channel(r);
      if (r.op == Op::Message) {
        if (!parse_message(r, m)) malformed("Message", chunk.offset);
        ++message_count;
      }
    }
    if (rs.cut()) malformed("Chunk", chunk.offset);
  }

  void read_metadata(const Record& r) {
    mcap::In in(r.content);
    McapMetadata md;
    md.name = in.str();
    md.values = read_string_map(in);
    if (!in.ok()) malformed("Metadata", r.offset);
    metadata.push_back(std::move(md));
  }

  void read_attachment(const Record& r) {
    mcap::In in(r.content);
    McapAttachment a;
    a.log_time_ns = in.u64();
    in.u64();  // create time
    a.name = in.str();
    a.media_type = in.str();
    const auto data = in.bytes(in.u64());
    const std::size_t crc_at = in.pos();
    const std::uint32_t crc = in.u32();
    if (!in.ok()) malformed("Attachment", r.offset);
    if (crc != 0 && mcap::crc32(r.content.first(crc_at)) != crc)
      throw InputError(path, "CRC mismatch in attachment '" + a.name + "'");
    a.data.assign(data.begin(), data.end());
    attachments.push_back(std::move(a));
  }

  void cut(std::string reason) {
    truncated = true;
    truncation_reason = std::move(reason);
  }

  void read() {
    const auto bytes = file->bytes();
    if (bytes.size() < mcap::kMagic.size() || !std::equal(mcap::kMagic.begin(), mcap::kMagic.end(), bytes.begin()))
      throw InputError(path, bytes.empty() ? "empty file, not MCAP" : "not an MCAP file (no MCAP magic at its start)");
    Records rs(bytes.subspan(mcap::kMagic.size()));
    Record r{};
    bool header = false, data_end = false, footer = false;
    while (!footer && rs.next(r)) {
      r.offset += mcap::kMagic.size();
      if (!header) {
        if (r.op != Op::Header) malformed("Header", r.offset);
        mcap::In in(r.content);
        profile = in.str();
        library = in.str();
        if (!in.ok()) malformed("Header", r.offset);
        header = true;
        continue;
      }
      switch (r.op) {
        case Op::Footer: footer = true; break;
        case Op::DataEnd: data_end = true; break;
        default: break;
      }
      if (data_end) continue;  // the summary repeats what the data section said
      switch (r.op) {
        case Op::Schema: read_schema(r); break;
        case Op::Channel: read_channel(r); break;
        case Op::Message: {
          McapMessage m;
          if (!parse_message(r, m)) malformed("Message", r.offset);
          ++message_count;
          data_records.push_back(r);
          break;
        }
        case Op::Chunk:
          scan_chunk(r);
          data_records.push_back(r);
          break;
        case Op::Metadata: read_metadata(r); break;
        case Op::Attachment: read_attachment(r); break;
        default: break;
      }
    }
    const std::size_t end = mcap::kMagic.size() + rs.pos();
    if (!header) {
      cut("the file ends inside its header");
    } else if (!footer) {
      cut(data_end ? "the file ends inside its summary (no footer)"
                   : "the file ends after byte " + std::to_string(end) + ", before its data end and footer "
                     "(a writer that did not close it)");
    } else if (bytes.size() - end < mcap::kMagic.size() ||
               !std::equal(mcap::kMagic.begin(), mcap::kMagic.end(), bytes.begin() + static_cast<std::ptrdiff_t>(end))) {
      cut("the closing magic after the footer is missing");
    }
  }
};

McapReader::McapReader(const std::string& path) {
  auto impl = std::make_shared<Impl>();
  impl->path = path;
  impl->file = std::make_unique<MappedFile>(path);
  impl->read();
  impl_ = std::move(impl);
}

const std::string& McapReader::profile() const { return impl_->profile; }
const std::string& McapReader::library() const { return impl_->library; }
const std::map<std::uint16_t, McapSchema>& McapReader::schemas() const { return impl_->schemas; }
const std::map<std::uint16_t, McapChannel>& McapReader::channels() const { return impl_->channels; }
const std::vector<McapMetadata>& McapReader::metadata() const { return impl_->metadata; }
const std::vector<McapAttachment>& McapReader::attachments() const { return impl_->attachments; }
bool McapReader::truncated() const { return impl_->truncated; }
const std::string& McapReader::truncation_reason() const { return impl_->truncation_reason; }
std::uint64_t McapReader::message_count() const { return impl_->message_count; }

void McapReader::for_each_message(const std::function<void(const McapMessage&)>& fn) const {
  const Impl& d = *impl_;
  std::vector<std::byte> buf;
  McapMessage m;
  for (const Record& r : d.data_records) {
    if (r.op == Op::Message) {
      Impl::parse_message(r, m);
      fn(m);
      continue;
    }
    std::span<const std::byte> records;
    d.chunk_records(r, buf, records);
    Records rs(records);
    Record inner{};
    while (rs.next(inner))
      if (inner.op == Op::Message && Impl::parse_message(inner, m)) fn(m);
  }
}

}  // namespace twistmocap::io
