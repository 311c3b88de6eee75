#pragma once
// Shared by the libFuzzer targets (docs/fuzzing.md). A target returns normally for every input
// that is rejected with the project's error type (io::InputError, bus::BusError) or accepted;
// anything else — another exception escaping, a broken invariant, a sanitizer report — is a
// finding, reported by aborting so that libFuzzer keeps the input.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

namespace twistmocap::fuzz {

/// Aborts with `what` when `ok` is false: an invariant the code under test promises.
inline void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A double from 8 raw bytes: every bit pattern, NaN, ±inf and denormals included (the wire
/// carries raw IEEE 754, and FuzzedDataProvider's floating point never yields NaN).
inline double bits_to_double(std::uint64_t bits) {
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

}  // namespace twistmocap::fuzz
