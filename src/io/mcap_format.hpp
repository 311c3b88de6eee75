#pragma once
// Private to io: the MCAP byte layout (https://mcap.dev/spec, major version 0) shared by the
// writer, the reader and recover. Every integer little endian; a record is
// <opcode u8><content length u64><content>; strings and byte blocks carry a u32 length
// (records blocks of a chunk and attachment data a u64), maps a u32 byte length.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace twistmocap::io::mcap {

inline constexpr std::array<std::byte, 8> kMagic{std::byte{0x89}, std::byte{'M'}, std::byte{'C'},
                                                 std::byte{'A'},  std::byte{'P'}, std::byte{'0'},
                                                 std::byte{'\r'}, std::byte{'\n'}};
/// Opcode (1) + content length (8).
inline constexpr std::size_t kRecordPrefix = 9;

enum class Op : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

/// Compression names as the spec spells them in Chunk records.
inline constexpr std::string_view kZstd = "zstd";
inline constexpr std::string_view kLz4 = "lz4";

/// CRC-32 (ISO-HDLC, the zlib one), continued from `crc` (0 to start).
std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0);

/// Appends little-endian fields to a byte buffer.
class Out {
 public:
  explicit Out(std::vector<std::byte>& buf) : buf_(buf) {}
  void u8(std::uint8_t v) { buf_.push_back(std::byte{v}); }
  void u16(std::uint16_t v) { le(v); }
  void u32(std::uint32_t v) { le(v); }
  void u64(std::uint64_t v) { le(v); }
  void bytes(std::span<const std::byte> b) { buf_.insert(buf_.end(), b.begin(), b.end()); }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(std::as_bytes(std::span(s.data(), s.size())));
  }
  /// Starts a record; finish it with end_record(the returned position).
  std::size_t begin_record(Op op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = buf_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) { patch_u64(at, buf_.size() - at - 8); }
  /// Starts a u32-length-prefixed block (map, array); finish with end_block.
  std::size_t begin_block() {
    const std::size_t at = buf_.size();
    u32(0);
    return at;
  }
  void end_block(std::size_t at) {
    const auto n = static_cast<std::uint32_t>(buf_.size() - at - 4);
    std::memcpy(buf_.data() + at, &n, 4);
  }
  void patch_u64(std::size_t at, std::uint64_t v) { std::memcpy(buf_.data() + at, &v, 8); }
  std::size_t size() const { return buf_.size(); }

 private:
  template <class T>
  void le(T v) {
    static_assert(std::endian::native == std::endian::little, "MCAP writer assumes a little-endian host");
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
  }
  std::vector<std::byte>& buf_;
};

/// Reads little-endian fields from a record's content; any read past the end sets !ok()
/// and returns zeros, so a parser checks once at the end.
class In {
 public:
  explicit In(std::span<const std::byte> b) : b_(b) {}
  std::uint8_t u8() { return get<std::uint8_t>(); }
  std::uint16_t u16() { return get<std::uint16_t>(); }
  std::uint32_t u32() { return get<std::uint32_t>(); }
  std::uint64_t u64() { return get<std::uint64_t>(); }
  std::span<const std::byte> bytes(std::uint64_t n) {
    if (!ok_ || n > b_.size() - pos_) {
      ok_ = false;
      return {};
    }
    auto s = b_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string str() {
    const auto s = bytes(u32());
    return std::string(reinterpret_cast<const char*>(s.data()), s.size());
  }
  /// The u32-prefixed block of a map or array, as its own reader.
  In block() { return In(bytes(u32())); }
  std::span<const std::byte> rest() { return bytes(b_.size() - pos_); }
  bool at_end() const { return pos_ == b_.size(); }
  bool ok() const { return ok_; }
  std::size_t pos() const { return pos_; }

 private:
  template <class T>
  T get() {
    T v{};
    if (!ok_ || sizeof(T) > b_.size() - pos_) {
      ok_ = false;
      return v;
    }
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::span<const std::byte> b_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace twistmocap::io::mcap
