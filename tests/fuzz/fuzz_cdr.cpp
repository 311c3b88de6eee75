// Wire bytes → message (bus::cdr::decode), for every type the project reads from DDS or from an
// MCAP recording. The first byte picks the type, the rest is the serialized payload (with its
// encapsulation header). A decoded message must encode, and decode again to the same bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz_support.hpp"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/error.hpp"

namespace {

using namespace twistmocap;

template <class T>
void round_trip(std::span<const std::byte> bytes) {
  T message;
  try {
    message = bus::cdr::decode<T>(bytes);
  } catch (const bus::BusError&) {
    return;  // rejected: fine
  }
  // Compared as bytes, not with ==: a NaN field is a valid message but never equal to itself.
  const std::vector<std::byte> once = bus::cdr::encode(message);
  const std::vector<std::byte> twice = bus::cdr::encode(bus::cdr::decode<T>(once));
  fuzz::require(once == twice, "decode(encode(decode(bytes))) encodes to the same bytes");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data + 1), size - 1);
  switch (data[0] % 10) {
    case 0: round_trip<bus::ImuSample>(bytes); break;
    case 1: round_trip<bus::ImuHubSample>(bytes); break;
    case 2: round_trip<bus::Skeleton>(bytes); break;
    case 3: round_trip<bus::Calibration>(bytes); break;
    case 4: round_trip<bus::Command>(bytes); break;
    case 5: round_trip<bus::Status>(bytes); break;
    case 6: round_trip<bus::ros2::TFMessage>(bytes); break;
    case 7: round_trip<bus::ros2::JointState>(bytes); break;
    case 8: round_trip<bus::ros2::String>(bytes); break;
    default: round_trip<bus::ros2::Imu>(bytes); break;
  }
  return 0;
}
