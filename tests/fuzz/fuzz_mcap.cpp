// MCAP recordings users hand us (`replay`, `process SESSION`, `recover`): the input is the file.
// McapReader reads it (chunks, zstd / lz4, CRCs, a file cut short), every message of one of our
// schemas is decoded as `replay` does; with the first byte odd, `recover` rewrites it too.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_support.hpp"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/error.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/mcap_reader.hpp"
#include "twistmocap/io/mcap_writer.hpp"

namespace {

using namespace twistmocap;

// McapReader takes a path (it maps the file): the input goes to a per-process file in /dev/shm.
const std::string& scratch(const char* what) {
  static const std::string in = "/dev/shm/twistmocap-fuzz-mcap-" + std::to_string(::getpid()) + ".mcap";
  static const std::string out = "/dev/shm/twistmocap-fuzz-mcap-" + std::to_string(::getpid()) + "-recovered.mcap";
  return what[0] == 'i' ? in : out;
}

template <class T>
void decode_if(const io::McapReader& reader, const io::McapMessage& m) {
  const auto channel = reader.channels().find(m.channel_id);
  if (channel == reader.channels().end()) return;
  const auto schema = reader.schemas().find(channel->second.schema_id);
  if (schema == reader.schemas().end() || schema->second.name != bus::cdr::schema_name<T>()) return;
  try {
    (void)bus::cdr::decode<T>(m.data);
  } catch (const bus::BusError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool recover = (data[0] & 1) != 0;
  std::FILE* f = std::fopen(scratch("in").c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  try {
    const io::McapReader reader(scratch("in"));
    std::uint64_t n = 0;
    reader.for_each_message([&](const io::McapMessage& m) {
      ++n;
      decode_if<bus::ImuSample>(reader, m);
      decode_if<bus::ImuHubSample>(reader, m);
      decode_if<bus::Skeleton>(reader, m);
      decode_if<bus::Calibration>(reader, m);
      decode_if<bus::Command>(reader, m);
      decode_if<bus::Status>(reader, m);
    });
    fuzz::require(n == reader.message_count(), "message_count() counts what for_each_message yields");
    if (recover) (void)io::recover_mcap(scratch("in"), scratch("out"));
  } catch (const io::InputError&) {
  } catch (const io::McapWriteError&) {
  }
  return 0;
}
