// The batched fast_atan2 (fast_atan2.hpp): one branch-free loop the compiler vectorises, then
// the rare special arguments (zeros, infinities, NaN) patched with std::atan2.
#include "twistmocap/core/angles/fast_atan2.hpp"

#include <cassert>

namespace twistmocap {

void fast_atan2_batch(std::span<const double> y, std::span<const double> x, std::span<double> out) {
  assert(y.size() == x.size() && out.size() == x.size());
  const std::size_t n = out.size();
  const double* yp = y.data();
  const double* xp = x.data();
  double* op = out.data();
  for (std::size_t i = 0; i < n; ++i) op[i] = fast_atan2_detail::atan2_finite(yp[i], xp[i]);
  for (std::size_t i = 0; i < n; ++i)
    if (fast_atan2_detail::special(yp[i], xp[i])) op[i] = std::atan2(yp[i], xp[i]);
}

}  // namespace twistmocap
