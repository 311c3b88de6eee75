// The incoming-sample path of the fusion node, without DDS: wire bytes → bus::cdr::decode →
// nodes::from_message → SubjectFusion::add (the FrameAssembler's verdict) → next_frame →
// nodes::to_message → cdr::encode, with commands and transport events in between. The input is
// a program of operations (FuzzedDataProvider): samples with arbitrary field values (NaN, ±inf,
// denormals, huge or negative stamps and sequence numbers), plausible 40 Hz samples so that
// frames are assembled and calibrations start, raw CDR payloads, hub samples, clock steps and
// commands with arbitrary hold times. The receiver's clock (`now`) only moves forward and stays
// within ±2^62 ns (it is ours, not the wire's); every field that comes off the wire is free.
#include <fuzzer/FuzzedDataProvider.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "fuzz_support.hpp"
#include "support/posed_sensors.hpp"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/error.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"
#include "twistmocap/nodes/fusion_messages.hpp"

namespace {

using namespace twistmocap;
constexpr std::int64_t kNowLimit = std::int64_t{1} << 62;

struct Program {
  /// The subject and what its sensors read in the two reference poses: the same for every
  /// input, so made once.
  struct Subject {
    BodyModel model = make_body_model(1.75);
    SensorMap map = default_sensor_map();
    std::array<std::array<Eigen::Quaterniond, 16>, 2> reading{};  // [T-pose?][sensor id]
    Subject() {
      for (auto& r : reading) r.fill(Eigen::Quaterniond::Identity());
      for (const auto& mount : make_mounts(model, map, Placement::Random, 11)) {
        reading[0][mount.sensor % 16] = test::earth_R_sensor(mount, test::reference_pose(CalibrationPose::NPose));
        reading[1][mount.sensor % 16] = test::earth_R_sensor(mount, test::reference_pose(CalibrationPose::TPose));
      }
    }
  };
  static const Subject& subject() {
    static const Subject s;
    return s;
  }

  FuzzedDataProvider in;
  SubjectFusion fusion;
  CalibrationPose held = CalibrationPose::NPose;  // what plausible samples show
  std::int64_t now = 0;
  std::array<std::uint64_t, 16> next_seq{};  // plausible samples: per sensor id 0–15
  std::uint64_t hub_seq = 0;

  Program(const std::uint8_t* data, std::size_t size, const SubjectFusionParams& params)
      : in(data, size), fusion(subject().model, subject().map, params) {
    now = in.ConsumeIntegralInRange<std::int64_t>(-kNowLimit / 2, kNowLimit / 2);
  }

  double any_double() { return fuzz::bits_to_double(in.ConsumeIntegral<std::uint64_t>()); }

  /// Every field from the input, unconstrained.
  bus::ImuSample any_sample() {
    bus::ImuSample m;
    m.subject_id = in.ConsumeIntegral<std::uint32_t>();
    m.sensor_id = in.ConsumeBool() ? in.ConsumeIntegralInRange<std::uint32_t>(0, 16) : in.ConsumeIntegral<std::uint32_t>();
    m.sequence_number = in.ConsumeIntegral<std::uint64_t>();
    m.sensor_stamp_ns = in.ConsumeIntegral<std::int64_t>();
    m.publish_stamp_ns = in.ConsumeIntegral<std::int64_t>();
    m.earth_R_sensor = {any_double(), any_double(), any_double(), any_double()};
    m.filter_flags = in.ConsumeIntegral<std::uint32_t>();
    m.has_gyro = in.ConsumeBool();
    m.gyro_rad_s = {any_double(), any_double(), any_double()};
    return m;
  }

  /// What a healthy sensor sends: next sequence number, stamp near now, the held reference
  /// pose's reading with a little jitter (so that the calibrator can find both poses still).
  /// `exact`: stamped now, no jitter, nothing taken from the input (so that the few hundred
  /// ticks a calibration needs fit in a short input).
  bus::ImuSample plausible_sample(std::uint32_t sensor, bool exact = false) {
    bus::ImuSample m;
    m.sensor_id = sensor;
    m.sequence_number = next_seq[sensor % next_seq.size()]++;
    m.sensor_stamp_ns = exact ? now : now - in.ConsumeIntegralInRange<std::int64_t>(-1'000'000, 60'000'000);
    m.publish_stamp_ns = now;
    Eigen::Quaterniond q = subject().reading[held == CalibrationPose::TPose][sensor % 16];
    if (!exact) {
      const Eigen::Quaterniond jitter(1.0, in.ConsumeIntegralInRange<int>(-10, 10) * 1e-3,
                                      in.ConsumeIntegralInRange<int>(-10, 10) * 1e-3,
                                      in.ConsumeIntegralInRange<int>(-10, 10) * 1e-3);
      q = (q * jitter).normalized();
    }
    m.earth_R_sensor = {q.w(), q.x(), q.y(), q.z()};
    return m;
  }
  bus::ImuSample plausible_sample() { return plausible_sample(in.ConsumeIntegralInRange<std::uint32_t>(1, 15)); }

  /// Samples one input may offer (100 ticks): enough for a calibration with the quick params (2 × 0.7 s
  /// still = 56 ticks of 15) and some tracking after it; more would make inputs slow, not deep.
  int budget = 1500;

  void offer(const bus::ImuSample& m) {
    --budget;
    const OrientationSample s = nodes::from_message(m);
    const SampleVerdict v = fusion.add(s, now);
    if (v == SampleVerdict::Accepted) {
      fuzz::require(check_unit_quaternion(s.earth_R_sensor) == QuaternionCheck::Unit,
                    "an accepted sample's quaternion is finite and unit");
      fuzz::require(fusion.map().segment_of(s.sensor).has_value(), "an accepted sample's sensor is mapped");
      fuzz::require(s.sensor_stamp_ns <= now + fusion.params().assembler.future_tolerance_ns,
                    "an accepted sample is not from the future");
    }
  }

  void advance(std::int64_t dt) {
    now = std::min(kNowLimit, now + dt);
    FusedFrame f;
    bus::Skeleton skeleton;
    std::vector<std::byte> bytes;
    // A long silence may release many frames; bounded so that a jump of the clock by years
    // does not make the run slow (each call returns one frame, there is no loop to hang in).
    for (int k = 0; k < 64 && fusion.next_frame(now, f); ++k) {
      nodes::to_message(f, {1, 1}, skeleton);
      for (const auto& p : skeleton.segments) {
        if (!p.valid) continue;
        const auto& q = p.world_R_segment;
        const auto& x = p.world_p_segment;
        fuzz::require(std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) &&
                          std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z),
                      "a valid segment's pose is finite");
      }
      bus::cdr::encode_into(skeleton, bytes);
    }
    if (fusion.status_due(now)) {
      const bus::Status status = nodes::status_message(fusion, {1, 1}, now, fusion.frames());
      bus::cdr::encode_into(status, bytes);
      fusion.status_reported(now);
    }
    (void)nodes::calibration_message(fusion, {1, 1}, now);
    (void)fusion.next_deadline(now);
  }

  void run() {
    for (int op = 0; op < 1500 && budget > 0 && in.remaining_bytes() > 0; ++op) {
      switch (in.ConsumeIntegralInRange<int>(0, 9)) {
        case 0: offer(any_sample()); break;
        case 1:
        case 2:
        case 3: offer(plausible_sample()); break;
        case 4: {  // whole 40 Hz ticks: every sensor, then the clock moves one period
          if (in.ConsumeIntegralInRange<int>(0, 15) == 0)
            held = held == CalibrationPose::NPose ? CalibrationPose::TPose : CalibrationPose::NPose;
          const int ticks = in.ConsumeIntegralInRange<int>(1, 40);  // up to 1 s of the pose
          const bool exact = in.ConsumeBool();
          for (int k = 0; k < ticks && budget > 0; ++k) {
            for (std::uint32_t s = 1; s <= 15; ++s) offer(plausible_sample(s, exact));
            advance(25'000'000);
          }
          break;
        }
        case 5: {  // raw wire bytes, either topic
          const bool hub = in.ConsumeBool();
          const std::vector<std::uint8_t> raw = in.ConsumeBytes<std::uint8_t>(in.ConsumeIntegralInRange<std::size_t>(0, 2048));
          const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(raw.data()), raw.size());
          try {
            if (hub) {
              for (const auto& m : bus::cdr::decode<bus::ImuHubSample>(bytes).samples) offer(m);
            } else {
              offer(bus::cdr::decode<bus::ImuSample>(bytes));
            }
          } catch (const bus::BusError&) {
          }
          break;
        }
        case 6: {  // a hub sample through the codec, as the hub topic delivers it
          bus::ImuHubSample h;
          h.sequence_number = hub_seq++;
          const std::size_t n = in.ConsumeIntegralInRange<std::size_t>(0, bus::kMaxHubSamples);
          for (std::size_t k = 0; k < n && in.remaining_bytes() > 0; ++k)
            h.samples.push_back(in.ConsumeBool() ? plausible_sample() : any_sample());
          for (const auto& m : bus::cdr::decode<bus::ImuHubSample>(bus::cdr::encode(h)).samples) offer(m);
          break;
        }
        case 7: {
          const bool big = in.ConsumeBool();
          advance(big ? in.ConsumeIntegralInRange<std::int64_t>(0, kNowLimit) : in.ConsumeIntegralInRange<std::int64_t>(0, 100'000'000));
          break;
        }
        case 8: {  // a command off the wire
          bus::Command c;
          c.source_id = in.ConsumeIntegralInRange<std::uint32_t>(0, 3);
          c.sequence_number = in.ConsumeIntegral<std::uint64_t>();
          c.kind = static_cast<bus::CommandKind>(in.ConsumeIntegralInRange<int>(0, 5));
          c.hold_s = in.ConsumeBool() ? any_double() : in.ConsumeIntegralInRange<int>(0, 40) * 0.1;
          try {
            c = bus::cdr::decode<bus::Command>(bus::cdr::encode(c));
          } catch (const bus::BusError&) {
            break;  // an enum value out of range: rejected at the codec
          }
          if (const auto command = nodes::from_message(c)) fusion.command(*command);
          break;
        }
        default: {
          const std::uint32_t sensor = in.ConsumeIntegralInRange<std::uint32_t>(0, 16);
          if (in.ConsumeBool()) fusion.deadline_missed(sensor); else fusion.sensor_lost(sensor);
        }
      }
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  SubjectFusionParams params;
  params.auto_calibrate = (data[0] & 1) != 0;
  if (data[0] & 2) params.heading_constraint = HeadingConstraintParams{};
  if (data[0] & 4) params.deadline_ns.reset();
  params.calibrator = test::quick_calibrator();  // a program of a few hundred ticks can finish one
  Program program(data + 1, size - 1, params);
  program.run();
  return 0;
}
