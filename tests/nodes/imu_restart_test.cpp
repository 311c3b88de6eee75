// An IMU node killed and restarted, with real processes (issue 13, item 3): `twistmocap fusion`
// and two `twistmocap imu` halves of one subject (--only-sensors 1-8 and 9-15, one --epoch-ns);
// a reliable Skeleton reader in the test. The second half is SIGKILLed, then started again:
//   - its segments are flagged stale soon after the kill (measured: wall time at the reader and
//     frame stamps; the bound asserted has a margin, see kStaleBound);
//   - the skeleton stays at 40 Hz meanwhile: no frame missing (frame stamps 25 ms apart) and
//     40 ± 2 frames in every second at the reader;
//   - the restarted node's samples (sequence numbers from 0 again) are accepted and its segments
//     are valid again within kRecoverBound of the restart.
// Control: run against a fusion without the restart rule (TWISTMOCAP_CLI of base f039d5f), the
// restarted half's samples are rejected as out of order and the test fails ("never valid
// again"); the rule itself is unit-tested (FrameAssemblerRestart). Each vendor in turn (all
// processes on one vendor, domains TWISTMOCAP_TEST_DOMAIN_ID and +1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "imu_restart_support.hpp"

namespace twistmocap::nodes::test {
namespace {

constexpr std::int64_t kMs = 1'000'000;
// The fusion flags a sensor stale at the first frame whose time is > stale_after (50 ms) past
// its newest sample: the frame 75 ms after that sample, i.e. 50–75 ms after the kill (a kill
// lands anywhere in a 25 ms tick) plus delivery. Asserted with a margin of 2× for a loaded
// CI machine; the measured figures are printed.
constexpr std::int64_t kStaleBound = 150 * kMs;
// The 1 s, with a margin for process start-up on a loaded machine (2×); printed. Fast
// DDS 2.9 discovers a new participant from its 5 initial announcements (100 ms apart) or else
// from the next periodic one (every 3 s): measured 0.3–2.3 s on this machine, so 4 s there.
constexpr std::int64_t kRecoverBound = 2000 * kMs;
constexpr std::int64_t kRecoverBoundFastDds = 4000 * kMs;

bool half_valid(const SkeletonSeen& s, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to; ++i)
    if (!s.valid[i] || s.stale[i]) return false;
  return true;
}
bool all_valid(const SkeletonSeen& s) { return s.calibrated && half_valid(s, 0, bus::kSegments); }
// Sensors 9–15 are on segments 8–14 (config/sensors/full_body.yaml: ids in segment order).
bool second_half_stale(const SkeletonSeen& s) {
  for (std::size_t i = 8; i < bus::kSegments; ++i)
    if (!s.stale[i]) return false;
  return true;
}

class ImuRestart : public ::testing::TestWithParam<bus::Vendor> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("twistmocap_imu_restart_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (CliProcess::killed_any) [[maybe_unused]] int rc = std::system("fastdds shm clean >/dev/null 2>&1");
    fs::remove_all(dir_);
  }
  std::vector<std::string> imu_args(const char* sensors, std::int64_t epoch) const {
    return {"imu", "--dds", vendor_name(GetParam()), "--domain", domain_, "--source", "quaternion", "--motion",
            "full_body", "--still-start-s", "0", "--calibration-still", "1.5", "--loop", "--duration", "30",
            "--only-sensors", sensors, "--epoch-ns", std::to_string(epoch), "--quiet"};
  }
  fs::path dir_;
  std::string domain_ = std::to_string(TWISTMOCAP_TEST_DOMAIN_ID + (GetParam() == bus::Vendor::FastDds ? 0 : 1));
};

TEST_P(ImuRestart, KilledHalfIsStaleAtFullRateAndValidAgainAfterRestart) {
  const bus::Vendor v = GetParam();
  std::vector<std::string> fusion_args{"fusion", "--dds", vendor_name(v), "--domain", domain_, "--duration", "40",
                                       "--quiet"};
  // For measurements: e.g. TWISTMOCAP_TEST_STALE_MS=30 (the fusion's --stale-ms).
  if (const char* e = std::getenv("TWISTMOCAP_TEST_STALE_MS"); e && *e) {
    fusion_args.push_back("--stale-ms");
    fusion_args.push_back(e);
  }
  CliProcess fusion(fusion_args, dir_, "fusion");
  SkeletonLog log(v, 1, std::stoi(domain_));
  const std::int64_t epoch = realtime_ns() + 1500 * kMs;  // both halves from motion time 0
  auto a = std::make_unique<CliProcess>(imu_args("1-8", epoch), dir_, "imu_a");
  auto b = std::make_unique<CliProcess>(imu_args("9-15", epoch), dir_, "imu_b");

  // Calibrated (N- then T-pose, ~4 s in) and every segment valid.
  ASSERT_TRUE(log.wait_for(all_valid, std::chrono::seconds(20)))
      << describe(log.seen()) << "\n" << fusion.err() << a->err() << b->err();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));

  // --- kill ---
  const std::int64_t killed = b->kill9();
  const auto stale = log.wait_for(second_half_stale, std::chrono::seconds(2));
  ASSERT_TRUE(stale) << "second half never flagged stale";
  // The first half stays valid meanwhile.
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));

  // --- restart (the same command: sequence numbers from 0, stamps on) ---
  const std::int64_t restarted = realtime_ns();
  b = std::make_unique<CliProcess>(imu_args("9-15", epoch), dir_, "imu_b2");
  const auto back = log.wait_for([&](const SkeletonSeen& s) { return s.stamp_ns > restarted && all_valid(s); },
                                 std::chrono::seconds(5));
  ASSERT_TRUE(back) << "restarted half never valid again" << b->err() << fusion.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto seen = log.seen();

  // Figures.
  const double stale_wall_ms = static_cast<double>(stale->arrival_ns - killed) / 1e6;
  const double stale_frame_ms = static_cast<double>(stale->stamp_ns - killed) / 1e6;
  std::int64_t last_valid_stamp = 0;
  for (const auto& s : seen)
    if (s.arrival_ns < killed && half_valid(s, 8, bus::kSegments)) last_valid_stamp = s.stamp_ns;
  const double recover_wall_ms = static_cast<double>(back->arrival_ns - restarted) / 1e6;
  std::printf("[%s] kill → second half stale at the reader after %.1f ms (frame stamp %.1f ms after the kill, "
              "%.1f ms after the last frame with it valid); restart → valid again after %.1f ms\n",
              vendor_name(v), stale_wall_ms, stale_frame_ms,
              static_cast<double>(stale->stamp_ns - last_valid_stamp) / 1e6, recover_wall_ms);
  EXPECT_LE(stale->arrival_ns - killed, kStaleBound);
  EXPECT_LE(back->arrival_ns - restarted, v == bus::Vendor::FastDds ? kRecoverBoundFastDds : kRecoverBound);

  // 40 Hz throughout, from a second before the kill to the end: no frame stamp missing, and
  // 40 ± 2 frames arrive in every whole second.
  std::vector<SkeletonSeen> window;
  for (const auto& s : seen)
    if (s.arrival_ns >= killed - 1000 * kMs) window.push_back(s);
  ASSERT_GE(window.size(), 100u);
  std::sort(window.begin(), window.end(), [](const auto& x, const auto& y) { return x.stamp_ns < y.stamp_ns; });
  int gaps = 0;
  for (std::size_t k = 1; k < window.size(); ++k) gaps += window[k].stamp_ns - window[k - 1].stamp_ns != 25 * kMs;
  EXPECT_EQ(gaps, 0);
  int worst_dev = 0;
  for (std::int64_t t = window.front().arrival_ns; t + 1000 * kMs <= window.back().arrival_ns; t += 1000 * kMs) {
    const int n = static_cast<int>(std::count_if(window.begin(), window.end(), [&](const SkeletonSeen& s) {
      return s.arrival_ns >= t && s.arrival_ns < t + 1000 * kMs;
    }));
    worst_dev = std::max(worst_dev, std::abs(n - 40));
  }
  std::printf("[%s] frames: %zu over the kill and restart, 0 expected gaps, %d found; worst second %d off 40\n",
              vendor_name(v), window.size(), gaps, worst_dev);
  EXPECT_LE(worst_dev, 2);
  // The first half valid, and the second half stale from its first stale frame to the restart.
  // On this shared 2-core machine an IMU process is sometimes descheduled for > 50 ms, and then
  // its segments are (rightly) stale for a frame or two: ≥ 95 % of the frames are asserted.
  std::size_t first_ok = 0, dead = 0, dead_stale = 0;
  for (const auto& s : window) {
    first_ok += half_valid(s, 0, 8);
    if (s.stamp_ns >= stale->stamp_ns && s.arrival_ns < restarted) {
      ++dead;
      dead_stale += second_half_stale(s);
    }
  }
  std::printf("[%s] first half valid in %zu of %zu frames; second half stale in %zu of %zu frames while dead\n",
              vendor_name(v), first_ok, window.size(), dead_stale, dead);
  EXPECT_GE(first_ok * 20, window.size() * 19);
  EXPECT_GE(dead, 60u);
  EXPECT_EQ(dead_stale, dead);
}

INSTANTIATE_TEST_SUITE_P(Vendors, ImuRestart, testing::Values(bus::Vendor::FastDds, bus::Vendor::Cyclone),
                         [](const testing::TestParamInfo<bus::Vendor>& i) { return std::string(vendor_name(i.param)); });

}  // namespace
}  // namespace twistmocap::nodes::test
