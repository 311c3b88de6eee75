#pragma once
// What the dashboard computes from the skeletons it receives, per subject: the trial's range of
// motion (core/metrics/range_of_motion.hpp, the same rules as the exports) and its gait cycles
// (core/metrics/gait.hpp), and their JSON for the page.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/core/metrics/gait.hpp"
#include "twistmocap/core/metrics/range_of_motion.hpp"

namespace twistmocap::nodes {

class SubjectAnalysis {
 public:
  /// `trial`: the frame belongs to the trial (calibrated, no calibration pose being held). Fed
  /// the message's own fields (JointAngleSamples, GaitLegSample): no SkeletonFrame is rebuilt.
  void add(const bus::Skeleton& skeleton, bool trial);
  void reset_rom(std::int64_t now_ns);
  void reset_gait();
  RangeOfMotion rom() const { return rom_.result(); }
  GaitResult gait() const { return gait_.result(); }
  std::int64_t rom_since_ns() const { return rom_since_ns_; }

 private:
  RangeOfMotionAccumulator rom_;
  GaitAnalyzer gait_;
  std::int64_t rom_since_ns_ = 0;
};

using SubjectAnalyses = std::vector<std::pair<std::uint32_t, const SubjectAnalysis*>>;
/// `/twistmocap/dashboard/rom` (docs/dashboard.md): per subject, every ISB angle that counted.
std::string rom_json(const SubjectAnalyses& subjects);
/// `/twistmocap/dashboard/gait`: per subject and side, cycles, stride, cadence, mean ± SD curves.
std::string gait_json(const SubjectAnalyses& subjects);

}  // namespace twistmocap::nodes
