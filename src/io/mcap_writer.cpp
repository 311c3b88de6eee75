#include "twistmocap/io/mcap_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>

#include <lz4frame.h>
#include <zstd.h>

#include "mcap_format.hpp"

namespace twistmocap::io {

using mcap::Op;

McapWriteError::McapWriteError(const std::string& path, const std::string& what)
    : std::runtime_error(path + ": " + what), path_(path) {}

namespace {

struct ChunkIndexEntry {
  std::uint64_t start_time = 0, end_time = 0;
  std::uint64_t chunk_start = 0, chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string_view compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct AttachmentIndexEntry {
  std::uint64_t offset = 0, length = 0, log_time = 0, data_size = 0;
  std::string name, media_type;
};

struct MetadataIndexEntry {
  std::uint64_t offset = 0, length = 0;
  std::string name;
};

std::string_view compression_name(McapCompression c) {
  switch (c) {
    case McapCompression::Zstd: return mcap::kZstd;
    case McapCompression::Lz4: return mcap::kLz4;
    case McapCompression::None: break;
  }
  return "";
}

void put_string_map(mcap::Out& o, const std::map<std::string, std::string>& map) {
  const auto m = o.begin_block();
  for (const auto& [k, v] : map) {
    o.str(k);
    o.str(v);
  }
  o.end_block(m);
}

void put_schema(mcap::Out& o, std::uint16_t id, const McapSchema& s) {
  const auto r = o.begin_record(Op::Schema);
  o.u16(id);
  o.str(s.name);
  o.str(s.encoding);
  o.str(s.data);  // u32 length + bytes: the same layout as a string
  o.end_record(r);
}

void put_channel(mcap::Out& o, std::uint16_t id, const McapChannel& c) {
  const auto r = o.begin_record(Op::Channel);
  o.u16(id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  put_string_map(o, c.metadata);
  o.end_record(r);
}

}  // namespace

struct McapWriter::Impl {
  std::string path;
  McapWriterOptions options;
  std::FILE* file = nullptr;
  bool closed = false;
  std::uint64_t offset = 0;  // bytes handed to the file

  std::vector<std::pair<std::uint16_t, McapSchema>> schemas;
  std::vector<std::pair<std::uint16_t, McapChannel>> channels;

  // The open chunk: its uncompressed records and, per channel, (log time, offset in records).
  std::vector<std::byte> chunk;
  std::uint64_t chunk_start_time = 0, chunk_end_time = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_messages;

  std::vector<std::byte> out;         // one record group on its way to the file
  std::vector<std::byte> compressed;  // scratch
  ZSTD_CCtx* zstd = nullptr;

  std::uint64_t message_count = 0;
  std::uint64_t message_start_time = std::numeric_limits<std::uint64_t>::max(), message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
  std::vector<ChunkIndexEntry> chunk_indexes;
  std::vector<AttachmentIndexEntry> attachment_indexes;
  std::vector<MetadataIndexEntry> metadata_indexes;

  [[noreturn]] void fail(int err) const { throw McapWriteError(path, std::strerror(err)); }

  void put(std::span<const std::byte> bytes) {
    if (!file) throw McapWriteError(path, "write after close");
    if (bytes.empty()) return;
    if (std::fwrite(bytes.data(), 1, bytes.size(), file) != bytes.size()) fail(errno ? errno : EIO);
    offset += bytes.size();
  }

  /// Compresses `chunk` into `compressed` (or leaves it: None); returns the bytes to store.
  std::span<const std::byte> compress() {
    switch (options.compression) {
      case McapCompression::Zstd: {
        // Level 1: on IMU streams levels 3 and 6 shrink the file by < 0.5 % at 1.6x and 2.5x
        // the time (bench_mcap): noisy doubles hardly compress, the rest compresses at any level.
        if (!zstd) zstd = ZSTD_createCCtx();
        compressed.resize(ZSTD_compressBound(chunk.size()));
        const std::size_t n = ZSTD_compressCCtx(zstd, compressed.data(), compressed.size(), chunk.data(),
                                                chunk.size(), /*level*/ 1);
        if (ZSTD_isError(n)) throw McapWriteError(path, std::string("zstd: ") + ZSTD_getErrorName(n));
        return std::span(compressed).first(n);
      }
      case McapCompression::Lz4: {
        LZ4F_preferences_t prefs{};
        prefs.frameInfo.contentSize = chunk.size();  // lets readers size their buffer
        compressed.resize(LZ4F_compressFrameBound(chunk.size(), &prefs));
        const std::size_t n =
            LZ4F_compressFrame(compressed.data(), compressed.size(), chunk.data(), chunk.size(), &prefs);
        if (LZ4F_isError(n)) throw McapWriteError(path, std::string("lz4: ") + LZ4F_getErrorName(n));
        return std::span(compressed).first(n);
      }
      case McapCompression::None: break;
    }
    return chunk;
  }

  /// The open chunk, then one Message Index record per channel in it.
  void write_chunk() {
    if (chunk.empty()) return;
    const auto stored = compress();
    out.clear();
    mcap::Out o(out);
    ChunkIndexEntry ix;
    ix.start_time = chunk_start_time;
    ix.end_time = chunk_end_time;
    ix.chunk_start = offset;
    ix.compression = compression_name(options.compression);
    ix.compressed_size = stored.size();
    ix.uncompressed_size = chunk.size();
    const auto r = o.begin_record(Op::Chunk);
    o.u64(chunk_start_time);
    o.u64(chunk_end_time);
    o.u64(chunk.size());
    o.u32(mcap::crc32(chunk));
    o.str(ix.compression);
    o.u64(stored.size());
    o.bytes(stored);
    o.end_record(r);
    ix.chunk_length = o.size();
    for (const auto& [channel, entries] : chunk_messages) {
      ix.message_index_offsets[channel] = offset + o.size();
      const auto m = o.begin_record(Op::MessageIndex);
      o.u16(channel);
      const auto a = o.begin_block();
      for (const auto& [time, at] : entries) {
        o.u64(time);
        o.u64(at);
      }
      o.end_block(a);
      o.end_record(m);
    }
    ix.message_index_length = o.size() - ix.chunk_length;
    put(out);
    chunk_indexes.push_back(std::move(ix));
    chunk.clear();
    chunk_messages.clear();
  }

  void flush_file() {
    if (std::fflush(file) != 0) fail(errno ? errno : EIO);
  }

  void write_summary() {
    out.clear();
    mcap::Out o(out);
    const std::uint64_t summary_start = offset;
    struct Group {
      Op op;
      std::size_t start, length;
    };
    std::vector<Group> groups;
    auto group = [&](Op op, auto&& body) {
      const std::size_t start = o.size();
      body();
      if (o.size() > start) groups.push_back({op, start, o.size() - start});
    };
    group(Op::Schema, [&] {
      for (const auto& [id, s] : schemas) put_schema(o, id, s);
    });
    group(Op::Channel, [&] {
      for (const auto& [id, c] : channels) put_channel(o, id, c);
    });
    group(Op::Statistics, [&] {
      const auto r = o.begin_record(Op::Statistics);
      o.u64(message_count);
      o.u16(static_cast<std::uint16_t>(schemas.size()));
      o.u32(static_cast<std::uint32_t>(channels.size()));
      o.u32(static_cast<std::uint32_t>(attachment_indexes.size()));
      o.u32(static_cast<std::uint32_t>(metadata_indexes.size()));
      o.u32(static_cast<std::uint32_t>(chunk_indexes.size()));
      o.u64(message_count ? message_start_time : 0);
      o.u64(message_count ? message_end_time : 0);
      const auto m = o.begin_block();
      for (const auto& [channel, n] : channel_message_counts) {
        o.u16(channel);
        o.u64(n);
      }
      o.end_block(m);
      o.end_record(r);
    });
    group(Op::ChunkIndex, [&] {
      for (const auto& ix : chunk_indexes) {
        const auto r = o.begin_record(Op::ChunkIndex);
        o.u64(ix.start_time);
        o.u64(ix.end_time);
        o.u64(ix.chunk_start);
        o.u64(ix.chunk_length);
        const auto m = o.begin_block();
        for (const auto& [channel, at] : ix.message_index_offsets) {
          o.u16(channel);
          o.u64(at);
        }
        o.end_block(m);
        o.u64(ix.message_index_length);
        o.str(ix.compression);
        o.u64(ix.compressed_size);
        o.u64(ix.uncompressed_size);
        o.end_record(r);
      }
    });
    group(Op::AttachmentIndex, [&] {
      for (const auto& ix : attachment_indexes) {
        const auto r = o.begin_record(Op::AttachmentIndex);
        o.u64(ix.offset);
        o.u64(ix.length);
        o.u64(ix.log_time);
        o.u64(ix.log_time);  // create time: we know only one
        o.u64(ix.data_size);
        o.str(ix.name);
        o.str(ix.media_type);
        o.end_record(r);
      }
    });
    group(Op::MetadataIndex, [&] {
      for (const auto& ix : metadata_indexes) {
        const auto r = o.begin_record(Op::MetadataIndex);
        o.u64(ix.offset);
        o.u64(ix.length);
        o.str(ix.name);
        o.end_record(r);
      }
    });
    const std::uint64_t summary_offset_start = summary_start + o.size();
    for (const auto& g : groups) {
      const auto r = o.begin_record(Op::SummaryOffset);
      o.u8(static_cast<std::uint8_t>(g.op));
      o.u64(summary_start + g.start);
      o.u64(g.length);
      o.end_record(r);
    }
    // Footer: its CRC covers the summary up to and including summary_offset_start.
    o.u8(static_cast<std::uint8_t>(Op::Footer));
    o.u64(8 + 8 + 4);
    o.u64(summary_start);
    o.u64(summary_offset_start);
    o.u32(mcap::crc32(out));
    o.bytes(mcap::kMagic);
    put(out);
  }
};

McapWriter::McapWriter(const std::string& path, McapWriterOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->options = std::move(options);
  impl_->file = std::fopen(path.c_str(), "wbe");  // e: not inherited by children we spawn
  if (!impl_->file) impl_->fail(errno);
  mcap::Out o(impl_->out);
  o.bytes(mcap::kMagic);
  const auto r = o.begin_record(Op::Header);
  o.str(impl_->options.profile);
  o.str(impl_->options.library);
  o.end_record(r);
  try {
    impl_->put(impl_->out);
  } catch (...) {
    std::fclose(impl_->file);
    throw;
  }
}

McapWriter::~McapWriter() {
  if (!impl_) return;
  try {
    close();
  } catch (const std::exception&) {
    // Contract: a destructor never throws; the caller who cares calls close().
  }
  if (impl_->file) std::fclose(impl_->file);
  ZSTD_freeCCtx(impl_->zstd);
}

std::uint16_t McapWriter::add_schema(const McapSchema& schema) {
  auto& d = *impl_;
  const auto id = static_cast<std::uint16_t>(d.schemas.size() + 1);
  d.schemas.emplace_back(id, schema);
  d.out.clear();
  mcap::Out o(d.out);
  put_schema(o, id, schema);
  d.put(d.out);
  return id;
}

std::uint16_t McapWriter::add_channel(const McapChannel& channel) {
  auto& d = *impl_;
  const auto id = static_cast<std::uint16_t>(d.channels.size());
  d.channels.emplace_back(id, channel);
  d.out.clear();
  mcap::Out o(d.out);
  put_channel(o, id, channel);
  d.put(d.out);
  return id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                               std::uint64_t publish_time_ns, std::span<const std::byte> data) {
  auto& d = *impl_;
  if (d.closed) throw McapWriteError(d.path, "write after close");
  if (channel_id >= d.channels.size())
    throw McapWriteError(d.path, "message on unknown channel " + std::to_string(channel_id));
  if (d.chunk.empty()) {
    d.chunk_start_time = log_time_ns;
    d.chunk_end_time = log_time_ns;
  }
  d.chunk_start_time = std::min(d.chunk_start_time, log_time_ns);
  d.chunk_end_time = std::max(d.chunk_end_time, log_time_ns);
  d.chunk_messages[channel_id].emplace_back(log_time_ns, d.chunk.size());
  mcap::Out o(d.chunk);
  const auto r = o.begin_record(Op::Message);
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time_ns);
  o.u64(publish_time_ns);
  o.bytes(data);
  o.end_record(r);
  ++d.message_count;
  ++d.channel_message_counts[channel_id];
  d.message_start_time = std::min(d.message_start_time, log_time_ns);
  d.message_end_time = std::max(d.message_end_time, log_time_ns);
  if (d.chunk.size() >= d.options.chunk_size) {
    d.write_chunk();
    d.flush_file();
  }
}

void McapWriter::write_metadata(const std::string& name, const std::map<std::string, std::string>& values) {
  auto& d = *impl_;
  d.out.clear();
  mcap::Out o(d.out);
  const auto r = o.begin_record(Op::Metadata);
  o.str(name);
  put_string_map(o, values);
  o.end_record(r);
  d.metadata_indexes.push_back({d.offset, o.size(), name});
  d.put(d.out);
}

void McapWriter::write_attachment(const std::string& name, const std::string& media_type,
                                  std::uint64_t log_time_ns, std::span<const std::byte> data) {
  auto& d = *impl_;
  d.out.clear();
  mcap::Out o(d.out);
  const auto r = o.begin_record(Op::Attachment);
  o.u64(log_time_ns);
  o.u64(log_time_ns);  // create time
  o.str(name);
  o.str(media_type);
  o.u64(data.size());
  o.bytes(data);
  // The CRC covers every field before it.
  o.u32(mcap::crc32(std::span(d.out).subspan(r + 8)));
  o.end_record(r);
  d.attachment_indexes.push_back({d.offset, o.size(), log_time_ns, data.size(), name, media_type});
  d.put(d.out);
}

void McapWriter::flush() {
  auto& d = *impl_;
  if (d.closed) return;
  d.write_chunk();
  d.flush_file();
}

void McapWriter::close() {
  auto& d = *impl_;
  if (d.closed) return;
  d.closed = true;  // even when it fails below: the destructor must not retry
  d.write_chunk();
  d.out.clear();
  mcap::Out o(d.out);
  const auto r = o.begin_record(Op::DataEnd);
  o.u32(0);  // data section CRC: not computed (the spec allows 0)
  o.end_record(r);
  d.put(d.out);
  d.write_summary();
  std::FILE* f = d.file;
  d.file = nullptr;
  const bool flushed = std::fflush(f) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !flushed) d.fail(flushed ? errno : err);
}

std::uint64_t McapWriter::messages_written() const { return impl_->message_count; }
std::uint64_t McapWriter::bytes_written() const { return impl_->offset; }
const std::string& McapWriter::path() const { return impl_->path; }

}  // namespace twistmocap::io
