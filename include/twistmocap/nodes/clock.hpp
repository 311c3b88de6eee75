#pragma once
// Wall-clock time for the nodes. Stamps on the wire are CLOCK_REALTIME nanoseconds
// (bus/messages.hpp), so that processes on one host — or on hosts synchronised by NTP/PTP —
// can compute latency. Nodes take a Clock so tests can inject time where it matters.

#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>

namespace twistmocap::nodes {

/// Returns "now" in nanoseconds on the wire clock.
using Clock = std::function<std::int64_t()>;

/// CLOCK_REALTIME in nanoseconds since the epoch.
inline std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The first multiple of period_ns at or after t_ns (t_ns ≥ 0).
inline std::int64_t next_grid_point(std::int64_t t_ns, std::int64_t period_ns) {
  return (t_ns + period_ns - 1) / period_ns * period_ns;
}

/// a − b for a local time and a stamp off the wire (any int64: a corrupt one must not overflow),
/// saturated at the int64 range.
inline std::int64_t stamp_difference(std::int64_t a, std::int64_t b) {
  std::int64_t d = 0;
  if (!__builtin_sub_overflow(a, b, &d)) return d;
  return b < 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
}

}  // namespace twistmocap::nodes
