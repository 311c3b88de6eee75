// IMU hosts on skewed clocks, with real processes (issue 13, item 4): one `twistmocap fusion`
// and three subjects, each split over two `twistmocap imu` processes (--only-sensors 1-8 and
// 9-15, one --epoch-ns, the same motion, placement and seed):
//   subject 1  both halves on the true clock            (the in-sync reference)
//   subject 2  second half --clock-offset-ms 1000       (a host 1 s ahead)
//   subject 3  second half --clock-offset-ms -1000 --clock-drift-ppm 100
// The fusion must calibrate every subject and give subjects 2 and 3 the frames of subject 1:
// every segment valid, not stale, and each joint's ISB angles within kAngleTolDeg of
// subject 1's at the same frame time (ground truth: the same motion, assembled in sync).
// Control: with a fusion that does not estimate offsets (TWISTMOCAP_TEST_FUSION_CLI = a build of
// base f039d5f) subject 2's second half is rejected as stamped in the future and subject 3's is
// stale (1 s behind): the test fails.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "imu_restart_support.hpp"

namespace twistmocap::nodes::test {
namespace {

constexpr std::int64_t kMs = 1'000'000;
// The mapped stamps are off by the smallest transport delay (≈ 0.1–1 ms on loopback) and the
// estimate's jitter (< 1 ms): at the motion's joint speeds (< 5 rad/s) that is < 0.3°; the
// tolerance has a margin of ~3×. Unmapped, a 1 s skew gives errors of tens of degrees.
constexpr double kAngleTolDeg = 1.0;

bool all_valid(const SkeletonSeen& s) {
  if (!s.calibrated) return false;
  for (std::size_t i = 0; i < bus::kSegments; ++i)
    if (!s.valid[i] || s.stale[i]) return false;
  return true;
}

TEST(ClockOffsetProcess, SkewedImuHostsGiveTheInSyncFrames) {
  const bus::Vendor v = bus::Vendor::Cyclone;
  const std::string domain = std::to_string(TWISTMOCAP_TEST_DOMAIN_ID);
  const fs::path dir = fs::temp_directory_path() / ("twistmocap_clock_offset_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    CliProcess fusion({"fusion", "--dds", vendor_name(v), "--domain", domain, "--duration", "30", "--quiet"}, dir,
                      "fusion");
    SkeletonLog log(v, 0, std::stoi(domain));
    const std::int64_t epoch = realtime_ns() + 1500 * kMs;
    std::vector<std::unique_ptr<CliProcess>> imus;
    const std::vector<std::vector<std::string>> skew = {{}, {"--clock-offset-ms", "1000"},
                                                        {"--clock-offset-ms", "-1000", "--clock-drift-ppm", "100"}};
    for (std::uint32_t subject = 1; subject <= 3; ++subject)
      for (const char* half : {"1-8", "9-15"}) {
        std::vector<std::string> args{"imu", "--dds", vendor_name(v), "--domain", domain, "--subject",
                                      std::to_string(subject), "--source", "quaternion", "--motion", "full_body",
                                      "--still-start-s", "0", "--calibration-still", "1.5", "--duration", "20",
                                      "--only-sensors", half, "--epoch-ns", std::to_string(epoch), "--quiet"};
        if (std::string(half) == "9-15") args.insert(args.end(), skew[subject - 1].begin(), skew[subject - 1].end());
        imus.push_back(std::make_unique<CliProcess>(args, dir, "imu_" + std::to_string(subject) + "_" + half));
      }
    // Calibrated and all valid, every subject; then 3 s of frames to compare.
    for (std::uint32_t subject = 1; subject <= 3; ++subject)
      EXPECT_TRUE(log.wait_for(all_valid, std::chrono::seconds(20), subject))
          << "subject " << subject << " never calibrated with every segment valid: " << describe(log.seen(subject))
          << "\n"
          << fusion.err() << imus[2 * subject - 1]->err();
    if (HasFailure()) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(3000));

    std::map<std::int64_t, SkeletonSeen> reference;
    std::int64_t from = 0;
    for (const auto& s : log.seen(1))
      if (all_valid(s)) {
        reference[s.stamp_ns] = s;
        if (from == 0) from = s.stamp_ns;
      }
    for (std::uint32_t subject = 2; subject <= 3; ++subject) {
      std::size_t compared = 0, invalid = 0, off = 0;
      std::vector<double> diffs;  // per frame: the largest ISB angle difference
      for (const auto& s : log.seen(subject)) {
        if (s.stamp_ns < from) continue;  // from the reference's first fully valid frame
        const auto r = reference.find(s.stamp_ns);
        if (r == reference.end()) continue;
        ++compared;
        if (!all_valid(s)) {
          ++invalid;
          continue;
        }
        double worst = 0.0;
        for (std::size_t j = 0; j < bus::kJoints; ++j) {
          const auto &a = s.joints[j], &b = r->second.joints[j];
          if (!a.isb_valid || !b.isb_valid) continue;
          worst = std::max({worst, std::abs(a.isb_first_deg - b.isb_first_deg),
                            std::abs(a.isb_second_deg - b.isb_second_deg), std::abs(a.isb_third_deg - b.isb_third_deg)});
        }
        diffs.push_back(worst);
        off += worst >= kAngleTolDeg;
      }
      std::sort(diffs.begin(), diffs.end());
      const double median = diffs.empty() ? 0.0 : diffs[diffs.size() / 2];
      std::printf("subject %u (%s): %zu frames compared with the in-sync subject, %zu not fully valid, ISB angle "
                  "difference median %.3f deg, max %.3f deg, %zu frames ≥ %.1f deg\n",
                  subject, subject == 2 ? "+1000 ms" : "-1000 ms, +100 ppm", compared, invalid, median,
                  diffs.empty() ? 0.0 : diffs.back(), off, kAngleTolDeg);
      EXPECT_GE(compared, 80u) << subject;
      // On this shared 2-core machine a process is sometimes descheduled for tens of ms: a late
      // sample then costs a frame a segment, or is held one period (≈ 3° here) — in either
      // subject, the in-sync reference too. ≤ 5 % of the frames may be off; without the
      // correction every frame of these subjects has half the body stale or invalid.
      EXPECT_LE((invalid + off) * 20, compared) << subject;
      EXPECT_LT(median, 0.2) << subject;
    }
  }
  if (CliProcess::killed_any) [[maybe_unused]] int rc = std::system("fastdds shm clean >/dev/null 2>&1");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace twistmocap::nodes::test
