#include "twistmocap/core/pipeline/sensor_streams.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace twistmocap {

namespace {
const Eigen::Quaterniond kNaNQuaternion(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0);
}  // namespace

Eigen::Quaterniond sample_at(const QuaternionStream& s, std::int64_t t_ns, std::size_t& cursor) {
  const auto& t = s.t_ns;
  const std::size_t n = std::min(t.size(), s.earth_R_sensor.size());
  if (n == 0 || t_ns < t[0] || t_ns > t[n - 1]) return kNaNQuaternion;
  if (cursor >= n || t[cursor] > t_ns) cursor = 0;
  while (cursor + 1 < n && t[cursor + 1] <= t_ns) ++cursor;
  if (t[cursor] == t_ns || cursor + 1 >= n) return s.earth_R_sensor[cursor];
  const double u = static_cast<double>(t_ns - t[cursor]) / static_cast<double>(t[cursor + 1] - t[cursor]);
  const Eigen::Quaterniond& a = s.earth_R_sensor[cursor];
  const Eigen::Quaterniond& b = s.earth_R_sensor[cursor + 1];
  if (!a.coeffs().allFinite() || !b.coeffs().allFinite()) return kNaNQuaternion;
  // Eigen's slerp takes the shorter arc (q and −q are the same rotation).
  return a.slerp(u, b);
}

QuaternionStream resample_stream(const QuaternionStream& s, double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) throw std::invalid_argument("resample_stream: rate must be > 0");
  QuaternionStream out;
  out.sensor = s.sensor;
  if (s.t_ns.empty()) return out;
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  const std::int64_t first = s.t_ns.front();
  std::int64_t t = (first >= 0 ? (first + period - 1) / period : first / period) * period;
  std::size_t cursor = 0;
  for (; t <= s.t_ns.back(); t += period) {
    out.t_ns.push_back(t);
    out.earth_R_sensor.push_back(sample_at(s, t, cursor));
  }
  return out;
}

}  // namespace twistmocap
