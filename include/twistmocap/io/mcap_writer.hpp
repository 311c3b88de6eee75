#pragma once
// Writing an MCAP file (https://mcap.dev/spec, version 0 "\x89MCAP0\r\n"): the container of
// `twistmocap record`, opened by Foxglove, Lichtblick and `ros2 bag` (the rosbag2 MCAP storage
// plugin, the default since ROS 2 Iron). This layer knows schemas, channels and byte payloads
// only; what the bytes mean (CDR of our messages, ros2msg schemas) is bus/cdr.hpp.
//
// Crash safety: messages go into chunks; a chunk is written out (and fflush'ed) when it reaches
// chunk_size or when flush() is called, so a recorder killed with SIGKILL leaves a file that
// is readable up to its last written chunk (McapReader, or `twistmocap recover` rewrites it
// with its summary and index).

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace twistmocap::io {

/// A schema record: name ("twistmocap_msgs/msg/ImuSample"), encoding ("ros2msg") and text.
struct McapSchema {
  std::string name;
  std::string encoding;
  std::string data;
};

/// A channel record: a topic of one schema, with its message encoding ("cdr") and metadata
/// (rosbag2 reads "offered_qos_profiles" from it).
struct McapChannel {
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

enum class McapCompression : std::uint8_t { None, Zstd, Lz4 };

struct McapWriterOptions {
  std::string profile = "ros2";          ///< header profile
  std::string library = "twistmocap";    ///< header library
  McapCompression compression = McapCompression::Zstd;
  std::size_t chunk_size = 1u << 20;     ///< uncompressed bytes before a chunk is written [B]
};

/// Thrown when the file cannot be created or written (disk full, permission): where = the
/// path, what = the system's reason ("No space left on device").
class McapWriteError : public std::runtime_error {
 public:
  McapWriteError(const std::string& path, const std::string& what);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

class McapWriter {
 public:
  /// Creates (truncates) the file and writes the magic and header. Throws McapWriteError.
  McapWriter(const std::string& path, McapWriterOptions options = {});
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  /// Closes the file if close() was not called (errors then are swallowed).
  ~McapWriter();

  /// Returns the schema id (1, 2, …). Schemas and channels are written before the first chunk
  /// that uses them and repeated in the summary.
  std::uint16_t add_schema(const McapSchema& schema);
  /// Returns the channel id (0, 1, …).
  std::uint16_t add_channel(const McapChannel& channel);

  /// One message. log_time: when the recorder received it; publish_time: the source's stamp
  /// [ns since the Unix epoch]. sequence: per channel counter. Throws McapWriteError.
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, std::span<const std::byte> data);

  /// A metadata record (e.g. name "twistmocap/session": subject, height, notes).
  void write_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  /// An attachment (e.g. the sensor map YAML).
  void write_attachment(const std::string& name, const std::string& media_type, std::uint64_t log_time_ns,
                        std::span<const std::byte> data);

  /// Writes the open chunk (if any) and fflush()es: everything so far survives a SIGKILL.
  void flush();
  /// Writes the last chunk, the summary (schemas, channels, chunk indexes, statistics), the
  /// footer and the closing magic. Idempotent. Throws McapWriteError.
  void close();

  std::uint64_t messages_written() const;
  /// Bytes handed to the file so far (after flush(): on disk).
  std::uint64_t bytes_written() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads `in` as far as it is readable (a file cut short by a crash included) and writes `out`
/// as a complete MCAP file with summary and index. Returns the number of messages kept.
/// Throws InputError (io/error.hpp) when `in` is not an MCAP file, McapWriteError for `out`.
std::uint64_t recover_mcap(const std::string& in, const std::string& out);

}  // namespace twistmocap::io
