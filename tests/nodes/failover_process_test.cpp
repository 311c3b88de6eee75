// Hot standby with real processes (issue 13, item 2): `twistmocap imu`, a primary `twistmocap
// fusion --strength 10` and a standby `--strength 1` of another (or the same) vendor, and an
// in-process reader of the other vendor. The primary is killed with SIGKILL: the standby's
// skeletons must reach the reader within 1 s (bounded by the Skeleton writer's 300 ms liveliness
// lease for Cyclone readers, the fusion's 500 ms participant lease for Fast DDS readers:
// docs/failover.md), calibrated, with the primary's angles (it follows the latched
// Calibration topic — it was started after the calibration poses, so it cannot have calibrated
// itself), and no reconfiguration. Then the primary is restarted (the other vendor, alternately)
// and takes over again, calibrated from the standby's latched calibration; and killed again.
//
// TWISTMOCAP_FAILOVER_KILLS=N (default 1): kills per vendor pair and test case, for the bench
// (tests/nodes/failover_bench.sh runs 20 and prints median / p90 / max of kill → first standby
// skeleton at the reader).

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <optional>
#include <thread>

#include "failover_support.hpp"

namespace twistmocap::failover_test {
namespace {

// The bound of the issue, asserted per kill. Expected: lease 300 ms + one frame (25 ms) + the
// reader's detection granularity; measured medians are in docs/failover.md. The margin to 1 s
// absorbs this 2-core machine's scheduling noise (±30 %, DDS-NOTES).
constexpr auto kFailoverBound = 1000ms;

int kills_per_pair() {
  const char* e = std::getenv("TWISTMOCAP_FAILOVER_KILLS");
  return e ? std::max(1, std::atoi(e)) : 1;
}

struct Pair {
  bus::Vendor primary, standby;
  std::string name() const { return vendor_name(primary) + "->" + vendor_name(standby); }
};

class Failover : public ::testing::TestWithParam<bus::Vendor> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("twistmocap_failover_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (Process::killed_any) [[maybe_unused]] int rc = std::system("fastdds shm clean >/dev/null 2>&1");
    if (!HasFailure()) fs::remove_all(dir_);
    else std::printf("logs kept in %s\n", dir_.c_str());
  }
  fs::path dir_;
};

TEST_P(Failover, KilledPrimaryGivesWayToTheStandbyWithinOneSecondWithTheSameCalibration) {
  const bus::Vendor standby_vendor = GetParam();
  const bus::Vendor other = standby_vendor == bus::Vendor::FastDds ? bus::Vendor::Cyclone : bus::Vendor::FastDds;
  const int kills = kills_per_pair();
  const std::int64_t epoch = realtime_ns();
  const double run_s = 30.0 + 8.0 * kills * 2;

  // The reader: the other vendor than the standby (TWISTMOCAP_FAILOVER_READER=fastdds|cyclone
  // picks one for the bench).
  const char* reader_env = std::getenv("TWISTMOCAP_FAILOVER_READER");
  const bus::Vendor reader = reader_env ? bus::parse_vendor(reader_env) : other;
  Watcher watcher(reader);
  Process imu(imu_args(other, epoch, run_s), dir_ / "imu.log");
  int generation = 0;
  auto start_primary = [&](bus::Vendor v) {
    return std::make_unique<Process>(fusion_args(v, 1, 10, {"--quiet"}),
                                     dir_ / ("primary_" + std::to_string(generation++) + ".log"));
  };
  auto primary = start_primary(other);

  // The primary calibrates from the motion's N-/T-pose (done at ~6.2 s).
  std::optional<bus::Calibration> first_calibration;
  ASSERT_TRUE(watcher.wait(
      [&](const auto& sk, const auto& cal) {
        for (const auto& c : cal)
          if (c.source_id == 1 && c.pose != bus::CalibrationPose::None) first_calibration = c;
        return first_calibration && !sk.empty() && sk.back().skeleton.source_id == 1 && sk.back().skeleton.calibrated;
      },
      20s))
      << primary->output();
  // Called under the watcher's lock: counts in what it passes.
  const auto announced = [&](const std::vector<bus::Calibration>& cal) {
    return std::count_if(cal.begin(), cal.end(), [&](const bus::Calibration& c) {
      return c.source_id == first_calibration->source_id && c.stamp_ns == first_calibration->stamp_ns;
    });
  };
  // The standby joins after the poses: it can only be calibrated by adopting the latched one,
  // which it re-announces with the origin unchanged.
  Process standby(fusion_args(standby_vendor, 2, 1), dir_ / "standby.log");
  ASSERT_TRUE(watcher.wait([&](const auto&, const auto& cal) { return announced(cal) >= 2; },
      10s))
      << "the standby did not adopt the primary's calibration\n"
      << standby.output();

  std::map<std::string, std::vector<double>> latencies_ms;
  int restarts = 0, uncalibrated_after_restart = 0;
  const auto since_index = [](const std::vector<Arrival>& all, std::size_t from) {
    return std::vector<Arrival>(all.begin() + static_cast<std::ptrdiff_t>(from), all.end());
  };
  std::vector<bus::Vendor> primaries;
  for (int k = 0; k < kills; ++k) {
    primaries.push_back(other);
    primaries.push_back(standby_vendor);
  }
  for (std::size_t k = 0; k < primaries.size(); ++k) {
    const Pair pair{primaries[k], standby_vendor};
    SCOPED_TRACE("kill " + std::to_string(k) + " " + pair.name());
    // The primary owns the skeletons, and the kill falls in the still N-pose with time to spare.
    ASSERT_TRUE(watcher.wait(
        [&](const auto& sk, const auto&) {
          return !sk.empty() && sk.back().skeleton.source_id == 1 && sk.back().skeleton.calibrated &&
                 kill_window(motion_time_s(sk.back().skeleton.frame_stamp_ns, epoch));
        },
        20s))
        << primary->output();
    const auto before = watcher.skeletons().size();
    const auto killed_at = Clock::now();
    primary->kill_now();
    ASSERT_TRUE(watcher.wait(
        [&](const auto& sk, const auto&) {
          for (std::size_t i = before; i < sk.size(); ++i)
            if (sk[i].skeleton.source_id == 2) return true;
          return false;
        },
        5s))
        << "no standby skeleton after the kill\n"
        << standby.output();
    const auto sk = watcher.skeletons();
    std::optional<Arrival> last_primary, first_standby;
    for (std::size_t i = 0; i < sk.size(); ++i) {
      if (sk[i].skeleton.source_id == 1 && sk[i].at <= killed_at) last_primary = sk[i];
      if (i >= before && sk[i].skeleton.source_id == 2 && !first_standby) first_standby = sk[i];
    }
    ASSERT_TRUE(last_primary && first_standby);
    const auto latency = first_standby->at - killed_at;
    latencies_ms[pair.name()].push_back(std::chrono::duration<double, std::milli>(latency).count());
    EXPECT_LE(latency, kFailoverBound);
    EXPECT_TRUE(first_standby->skeleton.calibrated);
    EXPECT_EQ(first_standby->skeleton.fusion_state, bus::FusionState::Tracking);
    // Same calibration, same still posture: the same angles (a jump would show here).
    ASSERT_TRUE(in_still_n_pose(motion_time_s(last_primary->skeleton.frame_stamp_ns, epoch)));
    ASSERT_TRUE(in_still_n_pose(motion_time_s(first_standby->skeleton.frame_stamp_ns, epoch)));
    EXPECT_LT(largest_angle_difference(last_primary->skeleton, first_standby->skeleton), 0.05);
    // The standby keeps the rate: frames follow each other without a gap once it owns.
    EXPECT_TRUE(watcher.wait(
        [&](const auto& s, const auto&) {
          return std::count_if(s.begin() + static_cast<std::ptrdiff_t>(before), s.end(),
                               [](const Arrival& a) { return a.skeleton.source_id == 2; }) >= 20;
        },
        2s));

    // Restart the primary (next vendor): it takes the skeletons back, calibrated from the
    // standby's latched calibration (it has no state file), and is killed in the next round.
    if (k + 1 == primaries.size()) break;
    const auto restart_from = watcher.skeletons().size();
    primary = start_primary(primaries[k + 1]);
    ASSERT_TRUE(watcher.wait(
        [&](const auto& s, const auto&) {
          for (std::size_t i = restart_from; i < s.size(); ++i)
            if (s[i].skeleton.source_id == 1 && s[i].skeleton.calibrated) return true;
          return false;
        },
        10s))
        << primary->output();
    // Reported, not asserted: skeletons of the restarted primary that reached the reader before
    // the standby's latched calibration had reached the primary (it owns them at once).
    for (const auto& a : since_index(watcher.skeletons(), restart_from))
      if (a.skeleton.source_id == 1 && !a.skeleton.calibrated) ++uncalibrated_after_restart;
    ++restarts;
  }
  std::printf("restarted primaries: %d, their uncalibrated skeletons before the first calibrated one: %d\n", restarts,
              uncalibrated_after_restart);
  const std::string summary = standby.stop();
  EXPECT_NE(summary.find("calibration of source 1 at " + std::to_string(first_calibration->stamp_ns)),
            std::string::npos)
      << summary;
  for (const auto& [name, v] : latencies_ms) {
    const Percentiles p = percentiles(v);
    std::printf("failover %s: %zu kills, kill -> first standby skeleton at the reader: median %.0f ms, p90 %.0f ms, "
                "max %.0f ms\n",
                name.c_str(), v.size(), p.median, p.p90, p.max);
  }
  std::fflush(stdout);
}

INSTANTIATE_TEST_SUITE_P(Vendors, Failover, ::testing::Values(bus::Vendor::Cyclone, bus::Vendor::FastDds),
                         [](const auto& info) { return vendor_name(info.param) + "_standby"; });

}  // namespace
}  // namespace twistmocap::failover_test
