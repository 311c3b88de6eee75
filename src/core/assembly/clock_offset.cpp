#include "twistmocap/core/assembly/clock_offset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace twistmocap {

ClockObservation ClockOffsetEstimator::observe(std::int64_t publish_ns, std::int64_t arrival_ns) {
  const std::int64_t d = arrival_ns - publish_ns;
  if (!offset_) {
    offset_ = d;
    first_arrival_ = last_arrival_ = arrival_ns;
    update_correcting();
    return ClockObservation::InLine;
  }
  // The envelope rises by at most rise_ppm of the receiver's elapsed time (arrivals out of
  // order by a few µs do not lower it).
  const std::int64_t dt = std::max<std::int64_t>(0, arrival_ns - last_arrival_);
  last_arrival_ = std::max(last_arrival_, arrival_ns);
  rise_carry_ += static_cast<double>(dt) * params_.rise_ppm * 1e-6;
  const double whole = std::floor(rise_carry_);
  rise_carry_ -= whole;
  const std::int64_t risen = *offset_ + static_cast<std::int64_t>(whole);

  const bool warm = arrival_ns - first_arrival_ >= params_.warmup_ns;
  if (warm && std::abs(d - risen) > params_.step_ns) {
    ++candidates_;
    // A step shows as one new, steady offset; a transport stall as delays that shrink sample by
    // sample, and a corrupt stamp as a single outlier: neither forms a consistent run.
    if (run_ > 0 && std::max(run_max_, d) - std::min(run_min_, d) <= params_.step_agree_ns) {
      ++run_;
      run_min_ = std::min(run_min_, d);
      run_max_ = std::max(run_max_, d);
    } else {
      run_ = 1;
      run_min_ = run_max_ = d;
      run_start_ = arrival_ns;
    }
    offset_ = risen;
    if (arrival_ns - run_start_ >= params_.step_confirm_ns) {
      offset_ = run_min_;
      ++steps_;
      run_ = 0;
      update_correcting();
      return ClockObservation::Step;
    }
    return ClockObservation::Candidate;
  }
  run_ = 0;
  offset_ = std::min(risen, d);
  update_correcting();
  return ClockObservation::InLine;
}

void ClockOffsetEstimator::update_correcting() {
  if (!params_.enabled) {
    correcting_ = false;
    return;
  }
  const std::int64_t a = std::abs(*offset_);
  if (a > params_.tolerance_ns) correcting_ = true;
  else if (a <= params_.release_ns) correcting_ = false;
}

}  // namespace twistmocap
