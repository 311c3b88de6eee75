// Quaternion averaging by the eigenvector method (Markley et al. 2007).

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "calibration_detail.hpp"
#include "twistmocap/core/calibration/calibrator.hpp"

namespace twistmocap {

QuaternionMean average_quaternions(const std::vector<Eigen::Quaterniond>& samples,
                                   double unit_norm_tolerance) {
  QuaternionMean out;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  std::vector<Eigen::Quaterniond> valid;
  valid.reserve(samples.size());
  for (const auto& q : samples) {
    if (check_unit_quaternion(q, unit_norm_tolerance) != QuaternionCheck::Unit) {
      ++out.rejected;
      continue;
    }
    const Eigen::Vector4d u = q.coeffs().normalized();
    M.noalias() += u * u.transpose();  // q qᵀ: the same for q and −q
    valid.emplace_back(u);  // Quaterniond(Vector4d) takes coeffs in storage order x,y,z,w
  }
  out.used = valid.size();
  if (valid.empty()) return out;
  // The maximizer of qᵀ M q over unit q (Markley et al.) is the top eigenvector.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(M);
  Eigen::Vector4d top = eig.eigenvectors().col(3);  // eigenvalues are sorted ascending
  if (top(3) < 0) top = -top;                       // w ≥ 0
  out.mean = Eigen::Quaterniond(top).normalized();
  for (const auto& q : valid) out.spread_rad = std::max(out.spread_rad, detail::angle_between(out.mean, q));
  return out;
}

}  // namespace twistmocap
