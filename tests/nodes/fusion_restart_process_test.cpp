// Fusion restarts with real processes (issue 13, item 3, fusion half): a fusion with
// `--state-dir` calibrates, is killed with SIGKILL and restarted with the same directory — its
// first skeletons are calibrated, with the angles of before the kill (the motion holds a still
// N-pose there), and no new N-/T-pose is needed (none comes before the motion's next loop).
// Control: restarted without the directory, it is not calibrated. A malformed state file of
// another subject is ignored with a warning. (A restart from a live peer's latched calibration
// is the second half of each round in failover_process_test.cpp.)

#include <gtest/gtest.h>

#include <optional>
#include <thread>

#include "failover_support.hpp"

namespace twistmocap::failover_test {
namespace {

class FusionRestart : public ::testing::TestWithParam<bus::Vendor> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("twistmocap_fusion_restart_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (Process::killed_any) [[maybe_unused]] int rc = std::system("fastdds shm clean >/dev/null 2>&1");
    if (!HasFailure()) fs::remove_all(dir_);
    else std::printf("logs kept in %s\n", dir_.c_str());
  }
  fs::path dir_;
};

/// The skeletons from index `from` on, of source 1.
std::vector<Arrival> since(const std::vector<Arrival>& all, std::size_t from) {
  std::vector<Arrival> out;
  for (std::size_t i = from; i < all.size(); ++i)
    if (all[i].skeleton.source_id == 1) out.push_back(all[i]);
  return out;
}

TEST_P(FusionRestart, RestartedWithItsStateDirIsCalibratedFromTheFirstSkeleton) {
  const bus::Vendor vendor = GetParam();
  const std::int64_t epoch = realtime_ns();
  const fs::path state = dir_ / "state";
  Watcher watcher(vendor == bus::Vendor::FastDds ? bus::Vendor::Cyclone : bus::Vendor::FastDds);
  Process imu(imu_args(vendor, epoch, 30.0), dir_ / "imu.log");
  const std::vector<std::string> with_state = {"--state-dir", state.string(), "--no-follow-calibration"};
  auto fusion = std::make_unique<Process>(fusion_args(vendor, 1, 10, with_state), dir_ / "fusion_0.log");

  ASSERT_TRUE(watcher.wait(
      [&](const auto& sk, const auto&) {
        return !sk.empty() && sk.back().skeleton.calibrated &&
               kill_window(motion_time_s(sk.back().skeleton.frame_stamp_ns, epoch));
      },
      20s))
      << fusion->output();
  ASSERT_TRUE(fs::exists(state / "subject_1.calibration"));
  { std::ofstream(state / "subject_9.calibration") << "twistmocap-calibration-state 1\nsubject 9\nsegm"; }
  fusion->kill_now();
  const bus::Skeleton before_kill = watcher.skeletons().back().skeleton;

  // Control: without the state dir (and no peer), the restarted fusion is not calibrated.
  std::size_t from = watcher.skeletons().size();
  auto control = std::make_unique<Process>(fusion_args(vendor, 1, 10), dir_ / "control.log");
  ASSERT_TRUE(watcher.wait([&](const auto& sk, const auto&) { return since(sk, from).size() >= 10; }, 10s))
      << control->output();
  for (const auto& a : since(watcher.skeletons(), from)) EXPECT_FALSE(a.skeleton.calibrated);
  control->kill_now();

  // Restarted with its state dir: calibrated at once, the same angles.
  from = watcher.skeletons().size();
  fusion = std::make_unique<Process>(fusion_args(vendor, 1, 10, with_state), dir_ / "fusion_1.log");
  ASSERT_TRUE(watcher.wait([&](const auto& sk, const auto&) { return since(sk, from).size() >= 10; }, 10s))
      << fusion->output();
  const auto after = since(watcher.skeletons(), from);
  for (const auto& a : after) {
    EXPECT_TRUE(a.skeleton.calibrated) << "frame " << a.skeleton.frame_sequence;
    ASSERT_TRUE(in_still_n_pose(motion_time_s(a.skeleton.frame_stamp_ns, epoch)));
    EXPECT_LT(largest_angle_difference(before_kill, a.skeleton), 0.05);
  }
  const std::string out = fusion->stop();
  EXPECT_NE(out.find("subject_9.calibration"), std::string::npos) << out;  // the warning
  EXPECT_NE(out.find("(ignored)"), std::string::npos) << out;
  EXPECT_NE(out.find("(1 adopted)"), std::string::npos) << out;
}

// One vendor in CI (the CI budget): the state file is the node's, not the vendor's; restarts
// from a live peer run with both vendors in failover_process_test.
INSTANTIATE_TEST_SUITE_P(Vendors, FusionRestart, ::testing::Values(bus::Vendor::Cyclone),
                         [](const auto& info) { return vendor_name(info.param); });

}  // namespace
}  // namespace twistmocap::failover_test
