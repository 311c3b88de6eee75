#pragma once
// Reading an MCAP file written by McapWriter or any other writer (schemas, channels, messages,
// metadata, attachments), including a file cut short by a crash: everything up to the last
// complete chunk or record is returned and truncated() says so.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "twistmocap/io/mcap_writer.hpp"

namespace twistmocap::io {

struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::byte> data;  ///< valid during the callback only
};

struct McapMetadata {
  std::string name;
  std::map<std::string, std::string> values;
};

struct McapAttachment {
  std::string name;
  std::string media_type;
  std::uint64_t log_time_ns = 0;
  std::vector<std::byte> data;
};

class McapReader {
 public:
  /// Reads the whole file. Throws InputError("<path>", ...) when it is not MCAP (bad magic,
  /// malformed record, CRC mismatch in a complete chunk, unknown compression).
  explicit McapReader(const std::string& path);

  const std::string& profile() const;
  const std::string& library() const;
  const std::map<std::uint16_t, McapSchema>& schemas() const;
  const std::map<std::uint16_t, McapChannel>& channels() const;
  const std::vector<McapMetadata>& metadata() const;
  const std::vector<McapAttachment>& attachments() const;
  /// The file ended before its footer (a killed writer); reason in plain words.
  bool truncated() const;
  const std::string& truncation_reason() const;

  /// Every message, in file order (for McapWriter's files: the order they were written).
  void for_each_message(const std::function<void(const McapMessage&)>& fn) const;
  std::uint64_t message_count() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace twistmocap::io
