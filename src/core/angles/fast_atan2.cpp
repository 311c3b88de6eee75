// The batched fast_atan2 (fast_atan2.hpp): one branch-free loop the compiler vectorises, then
// the rare special arguments (zeros, infinities, huge, NaN) patched with std::atan2.
#include "twistmocap/core/angles/fast_atan2.hpp"

#include <cassert>
#include <cstdint>

// On x86-64 the loop is also compiled for AVX2 and the variant picked once at load time by the
// CPU (GCC/Clang function multiversioning): four lanes instead of SSE2's two, and blends instead
// of and/andnot/or, for 2.3× the throughput here; the binary still runs on any x86-64. The
// results are the same bit for bit: the same IEEE operations in the same order ("avx2" does not
// enable FMA, so nothing is contracted).
// (Defining TWISTMOCAP_ATAN2_CLONES empty on the command line builds the baseline loop only.)
#if !defined(TWISTMOCAP_ATAN2_CLONES) && defined(__x86_64__) && defined(__ELF__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define TWISTMOCAP_ATAN2_CLONES __attribute__((target_clones("avx2", "default")))
#endif
#endif
#ifndef TWISTMOCAP_ATAN2_CLONES
#define TWISTMOCAP_ATAN2_CLONES
#endif

namespace twistmocap {
namespace {

/// Whether any argument pair is special, as a vectorised OR, so that the scalar patch loop runs
/// only when one is.
TWISTMOCAP_ATAN2_CLONES
bool atan2_finite_loop(const double* y, const double* x, double* out, std::size_t n) {
  std::int64_t any_special = 0;  // as wide as a double: a bool reduction would not vectorise
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = fast_atan2_detail::atan2_finite(y[i], x[i]);
    any_special |= fast_atan2_detail::special(y[i], x[i]) ? std::int64_t{1} : std::int64_t{0};
  }
  return any_special != 0;
}

}  // namespace

void fast_atan2_batch(std::span<const double> y, std::span<const double> x, std::span<double> out) {
  assert(y.size() == x.size() && out.size() == x.size());
  const std::size_t n = out.size();
  // Whole blocks of kBlock, then the rest padded to one block: the compiler's own scalar
  // remainder loop is not if-converted, and its branches would cost more than the block.
  constexpr std::size_t kBlock = 4;
  const std::size_t whole = n - n % kBlock;
  bool any_special = atan2_finite_loop(y.data(), x.data(), out.data(), whole);
  if (whole < n) {
    double ty[kBlock] = {0.0, 0.0, 0.0, 0.0}, tx[kBlock] = {1.0, 1.0, 1.0, 1.0}, to[kBlock];
    for (std::size_t i = whole; i < n; ++i) ty[i - whole] = y[i], tx[i - whole] = x[i];
    any_special |= atan2_finite_loop(ty, tx, to, kBlock);
    for (std::size_t i = whole; i < n; ++i) out[i] = to[i - whole];
  }
  if (!any_special) return;
  for (std::size_t i = 0; i < n; ++i)
    if (fast_atan2_detail::special(y[i], x[i])) out[i] = std::atan2(y[i], x[i]);
}

}  // namespace twistmocap
