// MCAP writer and reader (io/mcap_writer.hpp, io/mcap_reader.hpp): round trips with every
// compression, the file's structure read by a parser of the test's own (footer, summary,
// chunk indexes), files cut at every byte, a writer killed with SIGKILL, recover_mcap,
// a full disk (/dev/full) and files that are not MCAP.

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/input_error.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/mcap_reader.hpp"
#include "twistmocap/io/mcap_writer.hpp"

namespace twistmocap::io {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "twistmocap_mcap_XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~TempDir() { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

struct Written {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::vector<std::byte> data;
  friend bool operator==(const Written&, const Written&) = default;
};

std::vector<std::byte> payload(std::uint32_t seed, std::size_t size) {
  std::vector<std::byte> b(size);
  std::uint32_t x = seed * 2654435761u + 1;
  for (auto& v : b) {
    x = x * 1103515245u + 12345u;
    v = std::byte{static_cast<unsigned char>(x >> 24)};
  }
  return b;
}

const McapSchema kSchemaA{"test_msgs/msg/A", "ros2msg", "uint32 a\n"};
const McapSchema kSchemaB{"test_msgs/msg/B", "ros2msg", "string b\nfloat64[] c\n"};
const std::string kSensorMap = "sensors:\n  - {id: 1, segment: pelvis}\n";

/// Two schemas, three channels, `n` messages of varied sizes (in several chunks when
/// chunk_size is small), a metadata record and an attachment. Returns what was written.
std::vector<Written> write_file(McapWriter& w, int n) {
  const auto a = w.add_schema(kSchemaA);
  const auto b = w.add_schema(kSchemaB);
  EXPECT_EQ(a, 1);
  EXPECT_EQ(b, 2);
  const std::uint16_t c0 = w.add_channel({a, "twistmocap/imu", "cdr", {{"offered_qos_profiles", "- history: 3\n"}}});
  const std::uint16_t c1 = w.add_channel({b, "twistmocap/skeleton", "cdr", {}});
  w.write_metadata("twistmocap/session", {{"subject_id", "1"}, {"height_m", "1.75"}, {"notes", "walk, then sit"}});
  w.write_attachment("sensor_map.yaml", "application/yaml", 123, std::as_bytes(std::span(kSensorMap)));
  std::vector<Written> out;
  for (int i = 0; i < n; ++i) {
    const std::uint16_t ch = (i % 3 == 2) ? c1 : c0;
    if (i == n / 2) {
      // A channel added mid-recording, after messages of others.
      const auto c2 = w.add_channel({a, "twistmocap/status", "cdr", {}});
      EXPECT_EQ(c2, 2);
    }
    Written m{ch, static_cast<std::uint32_t>(i), 1'000'000'000ull + 10'000'000ull * static_cast<unsigned>(i),
              999'000'000ull + 10'000'000ull * static_cast<unsigned>(i), payload(static_cast<std::uint32_t>(i),
                                                                                static_cast<std::size_t>(i % 7) * 50)};
    if (i > n / 2 && i % 5 == 0) m.channel = 2;
    w.write_message(m.channel, m.sequence, m.log_time, m.publish_time, m.data);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<Written> read_messages(const McapReader& r) {
  std::vector<Written> v;
  r.for_each_message([&](const McapMessage& m) {
    v.push_back({m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, {m.data.begin(), m.data.end()}});
  });
  return v;
}

std::vector<std::byte> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(c.size());
  std::memcpy(b.data(), c.data(), c.size());
  return b;
}

void write_bytes(const std::string& path, std::span<const std::byte> b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// ---- an independent look at the layout (spec: https://mcap.dev/spec) --------------------

template <class T>
T le(std::span<const std::byte> b, std::size_t at) {
  T v{};
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

// The CRC-32 the spec names (zlib's), bit by bit: no table shared with the writer.
std::uint32_t crc32_bitwise(std::span<const std::byte> b) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const std::byte x : b) {
    c ^= std::to_integer<std::uint32_t>(x);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

struct Layout {
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
  std::map<std::uint8_t, int> summary_ops;  // opcode → records of the summary
  std::uint64_t statistics_messages = 0;
  std::uint32_t statistics_chunks = 0;
  std::vector<std::uint64_t> chunk_starts;  // from the chunk indexes
};

Layout layout_of(std::span<const std::byte> f) {
  Layout l;
  const std::size_t n = f.size();
  // ... <Footer: op 0x02, len 20, summary_start, summary_offset_start, crc><magic>
  const std::size_t footer = n - 8 - 29;
  EXPECT_EQ(std::to_integer<int>(f[footer]), 0x02);
  EXPECT_EQ(le<std::uint64_t>(f, footer + 1), 20u);
  l.summary_start = le<std::uint64_t>(f, footer + 9);
  l.summary_offset_start = le<std::uint64_t>(f, footer + 17);
  l.summary_crc = le<std::uint32_t>(f, footer + 25);
  EXPECT_EQ(l.summary_crc, crc32_bitwise(f.subspan(l.summary_start, footer + 25 - l.summary_start)));
  for (std::size_t at = l.summary_start; at < l.summary_offset_start;) {
    const auto op = std::to_integer<std::uint8_t>(f[at]);
    const auto len = le<std::uint64_t>(f, at + 1);
    ++l.summary_ops[op];
    if (op == 0x0B) {  // Statistics
      l.statistics_messages = le<std::uint64_t>(f, at + 9);
      l.statistics_chunks = le<std::uint32_t>(f, at + 9 + 8 + 2 + 4 + 4 + 4);
    }
    if (op == 0x08) l.chunk_starts.push_back(le<std::uint64_t>(f, at + 9 + 16));  // ChunkIndex
    at += 9 + len;
  }
  return l;
}

class McapRoundTrip : public ::testing::TestWithParam<McapCompression> {};

TEST_P(McapRoundTrip, EverythingWrittenIsReadBack) {
  TempDir dir;
  const auto path = dir.file("session.mcap");
  McapWriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size = 4096;  // several chunks
  opt.library = "twistmocap test";
  std::vector<Written> written;
  {
    McapWriter w(path, opt);
    written = write_file(w, 200);
    EXPECT_EQ(w.messages_written(), 200u);
    w.close();
    EXPECT_EQ(w.bytes_written(), fs::file_size(path));
    w.close();  // idempotent
    EXPECT_THROW(w.write_metadata("late", {}), McapWriteError);
    EXPECT_THROW(w.write_message(0, 0, 0, 0, {}), McapWriteError);
  }
  const McapReader r(path);
  EXPECT_FALSE(r.truncated()) << r.truncation_reason();
  EXPECT_EQ(r.profile(), "ros2");
  EXPECT_EQ(r.library(), "twistmocap test");
  ASSERT_EQ(r.schemas().size(), 2u);
  EXPECT_EQ(r.schemas().at(1).name, kSchemaA.name);
  EXPECT_EQ(r.schemas().at(2).data, kSchemaB.data);
  EXPECT_EQ(r.schemas().at(2).encoding, "ros2msg");
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(0).topic, "twistmocap/imu");
  EXPECT_EQ(r.channels().at(0).metadata.at("offered_qos_profiles"), "- history: 3\n");
  EXPECT_EQ(r.channels().at(1).schema_id, 2);
  EXPECT_EQ(r.channels().at(2).topic, "twistmocap/status");
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].name, "twistmocap/session");
  EXPECT_EQ(r.metadata()[0].values.at("notes"), "walk, then sit");
  ASSERT_EQ(r.attachments().size(), 1u);
  EXPECT_EQ(r.attachments()[0].name, "sensor_map.yaml");
  EXPECT_EQ(r.attachments()[0].media_type, "application/yaml");
  EXPECT_EQ(r.attachments()[0].log_time_ns, 123u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(r.attachments()[0].data.data()), r.attachments()[0].data.size()),
            kSensorMap);
  EXPECT_EQ(r.message_count(), 200u);
  EXPECT_EQ(read_messages(r), written);

  const auto bytes = file_bytes(path);
  Layout l = layout_of(bytes);
  EXPECT_EQ(l.statistics_messages, 200u);
  EXPECT_GT(l.statistics_chunks, 3u);
  EXPECT_EQ(l.chunk_starts.size(), l.statistics_chunks);
  EXPECT_EQ(l.summary_ops[0x03], 2);  // schemas repeated in the summary
  EXPECT_EQ(l.summary_ops[0x04], 3);  // channels
  EXPECT_EQ(l.summary_ops[0x0A], 1);  // attachment index
  EXPECT_EQ(l.summary_ops[0x0D], 1);  // metadata index
  for (const auto at : l.chunk_starts) EXPECT_EQ(std::to_integer<int>(bytes[at]), 0x06) << at;
  // Compression names as the spec spells them, in the first chunk record.
  const auto at = l.chunk_starts.front();
  const auto name_len = le<std::uint32_t>(bytes, at + 9 + 28);
  const std::string name(reinterpret_cast<const char*>(bytes.data() + at + 9 + 32), name_len);
  EXPECT_EQ(name, GetParam() == McapCompression::Zstd ? "zstd" : GetParam() == McapCompression::Lz4 ? "lz4" : "");
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(McapCompression::Zstd, McapCompression::Lz4, McapCompression::None));

TEST(McapReader, FileCutAtEveryByteGivesAPrefixOfTheMessages) {
  TempDir dir;
  const auto path = dir.file("full.mcap");
  McapWriterOptions opt;
  opt.chunk_size = 300;
  std::vector<Written> written;
  {
    McapWriter w(path, opt);
    written = write_file(w, 24);
    w.close();
  }
  const auto bytes = file_bytes(path);
  const auto cut_path = dir.file("cut.mcap");
  std::size_t last_count = 0;
  int throws = 0;
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    write_bytes(cut_path, std::span(bytes).first(cut));
    try {
      const McapReader r(cut_path);
      EXPECT_TRUE(r.truncated()) << cut;
      EXPECT_FALSE(r.truncation_reason().empty());
      const auto got = read_messages(r);
      ASSERT_LE(got.size(), written.size());
      EXPECT_TRUE(std::equal(got.begin(), got.end(), written.begin())) << "cut at " << cut;
      EXPECT_EQ(r.message_count(), got.size());
      EXPECT_GE(got.size(), last_count) << "fewer messages from a longer file, cut at " << cut;
      last_count = got.size();
    } catch (const InputError& e) {
      EXPECT_LT(cut, 8u) << "only a file shorter than the magic is refused: " << e.what();
      ++throws;
    }
  }
  EXPECT_EQ(throws, 8);
  EXPECT_EQ(last_count, written.size());  // a file cut in its summary keeps every message
}

TEST(McapReader, CorruptBytesGiveAnInputErrorOrAPrefixNeverACrash) {
  TempDir dir;
  for (const auto compression : {McapCompression::Zstd, McapCompression::Lz4, McapCompression::None}) {
    const auto path = dir.file("good.mcap");
    McapWriterOptions opt;
    opt.compression = compression;
    opt.chunk_size = 500;
    {
      McapWriter w(path, opt);
      write_file(w, 30);
      w.close();
    }
    const auto good = file_bytes(path);
    const auto bad_path = dir.file("bad.mcap");
    std::uint32_t x = 12345;
    int refused = 0, read = 0;
    for (int trial = 0; trial < 400; ++trial) {
      auto bytes = good;
      x = x * 1103515245u + 12345u;
      const std::size_t at = 8 + (x >> 8) % (bytes.size() - 8);
      if (trial % 2 == 0) {
        bytes[at] ^= std::byte{static_cast<unsigned char>(1u << (trial / 2 % 8))};
      } else {  // 8 bytes of garbage: a length or size field gone wild
        for (std::size_t k = 0; k < 8 && at + k < bytes.size(); ++k) bytes[at + k] = std::byte{0xFF};
      }
      write_bytes(bad_path, bytes);
      try {
        const McapReader r(bad_path);
        std::uint64_t n = 0;
        r.for_each_message([&](const McapMessage&) { ++n; });
        EXPECT_LE(n, 30u + 1u);
        ++read;
      } catch (const InputError&) {
        ++refused;
      }
    }
    EXPECT_GT(refused, 0);
    EXPECT_GT(read, 0);  // e.g. a flipped byte in the summary, or in a payload of an unchecked record
  }
}

TEST(McapWriter, KilledWriterLeavesEverythingFlushedAndRecoverRestoresIt) {
  TempDir dir;
  const auto path = dir.file("killed.mcap");
  const int messages = 50;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    McapWriter w(path);
    std::vector<Written> written = write_file(w, messages);
    w.flush();
    // Written after the last flush: lost with the process (in the open chunk).
    w.write_message(0, 999, 5'000'000'000ull, 5'000'000'000ull, payload(1, 10));
    ::kill(::getpid(), SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  McapWriter expected_writer(dir.file("unused.mcap"));
  const auto expected = write_file(expected_writer, messages);

  const McapReader cut(path);
  EXPECT_TRUE(cut.truncated());
  EXPECT_EQ(read_messages(cut), expected);
  EXPECT_EQ(cut.metadata().size(), 1u);
  EXPECT_EQ(cut.attachments().size(), 1u);

  const auto fixed = dir.file("recovered.mcap");
  EXPECT_EQ(recover_mcap(path, fixed), static_cast<std::uint64_t>(messages));
  const McapReader r(fixed);
  EXPECT_FALSE(r.truncated()) << r.truncation_reason();
  EXPECT_EQ(read_messages(r), expected);
  EXPECT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.schemas().at(2).data, kSchemaB.data);
  EXPECT_EQ(r.metadata().at(0).values.at("height_m"), "1.75");
  EXPECT_EQ(r.attachments().at(0).name, "sensor_map.yaml");
  EXPECT_EQ(layout_of(file_bytes(fixed)).statistics_messages, static_cast<std::uint64_t>(messages));
}

TEST(McapWriter, FullDiskThrowsWithTheSystemsReason) {
  McapWriterOptions opt;
  opt.chunk_size = 1000;
  McapWriter w("/dev/full", opt);
  const auto data = payload(3, 200);
  w.add_channel({w.add_schema(kSchemaA), "t", "cdr", {}});
  try {
    for (int i = 0; i < 100000; ++i) w.write_message(0, 0, 0, 0, data);
    FAIL() << "no error writing to /dev/full";
  } catch (const McapWriteError& e) {
    EXPECT_EQ(e.path(), "/dev/full");
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
  EXPECT_THROW(w.close(), McapWriteError);
}

TEST(McapWriter, FullDiskOnFlushAndClose) {
  {
    McapWriter w("/dev/full");
    w.add_schema(kSchemaA);
    w.add_channel({1, "t", "cdr", {}});
    w.write_message(0, 1, 2, 3, payload(1, 10));
    EXPECT_THROW(w.flush(), McapWriteError);
  }
  {
    McapWriter w("/dev/full");
    EXPECT_THROW(w.close(), McapWriteError);
  }
  {
    McapWriter w("/dev/full");  // destructor: close() fails, swallowed, no crash
  }
}

TEST(McapWriter, UnwritablePathThrows) {
  try {
    McapWriter w("/nonexistent-dir/x.mcap");
    FAIL();
  } catch (const McapWriteError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOENT)), std::string::npos);
  }
}

TEST(McapReader, RefusesWhatIsNotMcap) {
  TempDir dir;
  const auto csv = dir.file("raw.csv");
  std::ofstream(csv) << "t,qw,qx,qy,qz\n0,1,0,0,0\n";
  EXPECT_INPUT_ERROR(test::input_error_of([&] { McapReader r(csv); }), csv, "not an MCAP file");
  const auto empty = dir.file("empty.mcap");
  std::ofstream(empty).close();
  EXPECT_INPUT_ERROR(test::input_error_of([&] { McapReader r(empty); }), empty, "empty");
  const auto missing = dir.file("missing.mcap");
  EXPECT_INPUT_ERROR(test::input_error_of([&] { McapReader r(missing); }), missing, "No such file");
  EXPECT_THROW(recover_mcap(csv, dir.file("out.mcap")), InputError);
}

TEST(McapReader, CorruptChunkIsAnErrorNotGarbage) {
  TempDir dir;
  const auto path = dir.file("c.mcap");
  McapWriterOptions opt;
  opt.compression = McapCompression::None;  // so that a flipped byte is a payload byte
  {
    McapWriter w(path, opt);
    write_file(w, 20);
    w.close();
  }
  auto bytes = file_bytes(path);
  const auto l = layout_of(bytes);
  const std::size_t at = l.chunk_starts.front() + 9 + 40 + 60;  // inside the chunk's records
  bytes[at] ^= std::byte{0x01};
  write_bytes(path, bytes);
  EXPECT_INPUT_ERROR(test::input_error_of([&] { McapReader r(path); }), path, "CRC mismatch in chunk");
}

// Found by fuzz_mcap (docs/fuzzing.md): a 3.6 KB file whose lz4 chunk claims 1.7 GB
// uncompressed made the reader allocate (and zero) all of it before finding the data short;
// std::bad_alloc instead of an InputError where memory is tight. Now the buffer grows with the
// output. Control: the child has 256 MB of address space more than it uses now, far less than
// the claim, so the old reader dies of bad_alloc there (exit code ≠ 0).
TEST(McapReader, ChunkClaimingGigabytesIsAnErrorWithoutAllocatingThem) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "RLIMIT_AS and AddressSanitizer's shadow memory do not mix";
#else
  const std::string path = TWISTMOCAP_TEST_DATA "/fuzz/mcap_lz4_chunk_claims_1.7GB.mcap";
  ASSERT_TRUE(fs::exists(path));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::ifstream status("/proc/self/statm");
    long pages = 0;
    status >> pages;
    const rlim_t limit = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (256u << 20);
    const rlimit r{limit, limit};
    ::setrlimit(RLIMIT_AS, &r);
    try {
      McapReader reader(path);
      ::_exit(2);  // read without an error: not what this file is
    } catch (const InputError& e) {
      ::_exit(std::strstr(e.what(), "does not decompress") ? 0 : 3);
    } catch (...) {
      ::_exit(4);  // std::bad_alloc
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "2: no error, 3: another error, 4: bad_alloc";
#endif
}

}  // namespace
}  // namespace twistmocap::io
