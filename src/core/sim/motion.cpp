#include "twistmocap/core/sim/motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "twistmocap/core/lie/so3.hpp"

namespace twistmocap {

BodyState BodyState::reference() {
  BodyState s;
  s.parent_R_child.fill(Eigen::Quaterniond::Identity());
  return s;
}

double smootherstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (u * (6.0 * u - 15.0) + 10.0);
}

BodyState blend(const BodyState& a, const BodyState& b, double s) {
  BodyState out;
  for (std::size_t j = 0; j < kJointCount; ++j)
    out.parent_R_child[j] = a.parent_R_child[j].slerp(s, b.parent_R_child[j]).normalized();
  const Eigen::Quaterniond ra(a.world_T_root.rotation());
  const Eigen::Quaterniond rb(b.world_T_root.rotation());
  out.world_T_root = SE3(ra.slerp(s, rb).normalized().toRotationMatrix(),
                         (1.0 - s) * a.world_T_root.translation() + s * b.world_T_root.translation());
  return out;
}

namespace {

// Cumulative cubic B-spline basis B̃₁..B̃₃ on u ∈ [0, 1] (Kim, Kim & Shin 1995).
struct CumulativeBasis {
  double b1, b2, b3;
  explicit CumulativeBasis(double u) {
    const double u2 = u * u, u3 = u2 * u;
    b1 = (5.0 + 3.0 * u - 3.0 * u2 + u3) / 6.0;
    b2 = (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u3) / 6.0;
    b3 = u3 / 6.0;
  }
};

// R(u) = R₀ · exp(B̃₁ log(R₀⁻¹R₁)) · exp(B̃₂ log(R₁⁻¹R₂)) · exp(B̃₃ log(R₂⁻¹R₃)).
Eigen::Quaterniond spline_rotation(const Eigen::Quaterniond (&q)[4], const CumulativeBasis& b) {
  Eigen::Quaterniond r = q[0];
  r = r * quaternion_exp(b.b1 * rotation_vector(q[0].conjugate() * q[1]));
  r = r * quaternion_exp(b.b2 * rotation_vector(q[1].conjugate() * q[2]));
  r = r * quaternion_exp(b.b3 * rotation_vector(q[2].conjugate() * q[3]));
  return r.normalized();
}

}  // namespace

SampledMotion::SampledMotion(double frame_time_s, std::vector<BodyState> frames,
                             std::vector<MotionPhase> phases)
    : dt_(frame_time_s), frames_(std::move(frames)), phases_(std::move(phases)) {
  if (!(dt_ > 0.0) || !std::isfinite(dt_)) throw std::invalid_argument("SampledMotion: frame time must be > 0");
  if (frames_.empty()) throw std::invalid_argument("SampledMotion: no frames");
}

double SampledMotion::duration_s() const { return dt_ * static_cast<double>(frames_.size() - 1); }

BodyState SampledMotion::state(double t_s) const {
  const long n = static_cast<long>(frames_.size());
  if (n == 1) return frames_.front();
  if (!std::isfinite(t_s)) t_s = 0.0;
  const double x = std::clamp(t_s, 0.0, duration_s()) / dt_;
  long i = static_cast<long>(std::floor(x));
  if (i >= n - 1) i = n - 2;  // t = duration: evaluate the last interval at u = 1
  const double u = x - static_cast<double>(i);
  const CumulativeBasis b(u);

  // Control points i−1 .. i+2; outside the data extrapolate at constant velocity:
  // q₋₁ = q₀ (q₁⁻¹ q₀), p₋₁ = 2p₀ − p₁ (and the same at the end).
  auto rot_at = [&](long k, auto get) -> Eigen::Quaterniond {
    if (k < 0) { const auto q0 = get(0), q1 = get(1); return (q0 * (q1.conjugate() * q0)).normalized(); }
    if (k >= n) { const auto a = get(n - 1), p = get(n - 2); return (a * (p.conjugate() * a)).normalized(); }
    return get(k);
  };
  auto pos_at = [&](long k) -> Eigen::Vector3d {
    if (k < 0) return 2.0 * frames_[0].world_T_root.translation() - frames_[1].world_T_root.translation();
    if (k >= n) return 2.0 * frames_[n - 1].world_T_root.translation() - frames_[n - 2].world_T_root.translation();
    return frames_[static_cast<std::size_t>(k)].world_T_root.translation();
  };

  BodyState out;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    auto get = [&](long k) { return frames_[static_cast<std::size_t>(k)].parent_R_child[j]; };
    Eigen::Quaterniond q[4];
    for (int c = 0; c < 4; ++c) q[c] = rot_at(i - 1 + c, get);
    out.parent_R_child[j] = spline_rotation(q, b);
  }
  auto get_root = [&](long k) { return Eigen::Quaterniond(frames_[static_cast<std::size_t>(k)].world_T_root.rotation()); };
  Eigen::Quaterniond q[4];
  for (int c = 0; c < 4; ++c) q[c] = rot_at(i - 1 + c, get_root);
  Eigen::Vector3d p[4];
  for (int c = 0; c < 4; ++c) p[c] = pos_at(i - 1 + c);
  const Eigen::Vector3d pos = p[0] + b.b1 * (p[1] - p[0]) + b.b2 * (p[2] - p[1]) + b.b3 * (p[3] - p[2]);
  out.world_T_root = SE3(spline_rotation(q, b).toRotationMatrix(), pos);
  return out;
}

}  // namespace twistmocap
