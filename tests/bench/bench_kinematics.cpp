// Full-body forward kinematics: product of exponentials (ours) vs the per-DoF rotation-matrix
// chain (ours, the paper's baseline) vs orocos-kdl, on the same 15-segment, 30-DoF body; and one
// whole frame of the per-frame API.
//
// Fairness: every variant computes all 15 segment frames of the same tree at the same joint
// centres, from inputs computed beforehand, into preallocated outputs. Each takes the input it
// naturally has — PoE: one quaternion per joint (what calibrated IMUs give); chain and KDL: one
// angle per DoF — and neither pays for converting the other's input (dof_angles_to_rotations is
// timed separately). KDL is built as RotX/RotY/RotZ joints behind fixed offset segments and solved
// chain by chain so that no segment is computed twice (tests/bench/kdl_body.hpp). PoE and chain
// also compute the 15 segment tips and the joint positions; BM_KdlTreeAndTips adds the tips to
// KDL for a like-for-like total. 256 different random poses are cycled through. BM_FrameAngles
// times the angle half of a full frame on its own (profile split for docs/benchmarks.md).
//
// Run: build-*/bin/bench_kinematics --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "kdl_body.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/kinematics/rotation_chain.hpp"

namespace {

using namespace twistmocap;

constexpr std::size_t kPoses = 256;

struct Fixture {
  BodyModel model = make_body_model(1.75);
  std::vector<DofAngles> angles;
  std::vector<JointRotations> rotations;
  Fixture() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-std::acos(-1.0) / 2, std::acos(-1.0) / 2);
    for (std::size_t i = 0; i < kPoses; ++i) {
      DofAngles a{};
      for (auto& j : a)
        for (auto& x : j) x = u(rng);
      angles.push_back(a);
      rotations.push_back(dof_angles_to_rotations(model, a));
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_ProductOfExponentials(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    Kinematics k = forward_kinematics(f.model, f.rotations[i++ % kPoses]);
    benchmark::DoNotOptimize(k);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ProductOfExponentials);

void BM_PerDofRotationChain(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    Kinematics k = rotation_chain(f.model, f.angles[i++ % kPoses]);
    benchmark::DoNotOptimize(k);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PerDofRotationChain);

void BM_KdlTree(benchmark::State& state) {
  const Fixture& f = fixture();
  bench::KdlBody kdl(f.model);
  std::array<KDL::Frame, kSegmentCount> frames;
  std::size_t i = 0;
  for (auto _ : state) {
    kdl.forward(f.angles[i++ % kPoses], frames);
    benchmark::DoNotOptimize(frames);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_KdlTree);

void BM_KdlTreeAndTips(benchmark::State& state) {
  const Fixture& f = fixture();
  bench::KdlBody kdl(f.model);
  std::array<KDL::Frame, kSegmentCount> frames;
  std::array<KDL::Vector, kSegmentCount> tips;
  std::size_t i = 0;
  for (auto _ : state) {
    kdl.forward(f.angles[i++ % kPoses], frames);
    kdl.tips(frames, tips);
    benchmark::DoNotOptimize(frames);
    benchmark::DoNotOptimize(tips);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_KdlTreeAndTips);

void BM_DofAnglesToRotations(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    JointRotations q = dof_angles_to_rotations(f.model, f.angles[i++ % kPoses]);
    benchmark::DoNotOptimize(q);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DofAnglesToRotations);

/// The angle half of a frame on its own: frame_angles() from the 14 joint rotation matrices
/// (as the PoE factors leave them) to the ISB and inter-segment angles, 46 atan2 in one batch.
void BM_FrameAngles(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<JointRotationMatrices> m(kPoses);
  for (std::size_t p = 0; p < kPoses; ++p)
    for (std::size_t j = 0; j < kJointCount; ++j) m[p][j] = f.rotations[p][j].toRotationMatrix();
  IsbAngles isb;
  InterSegmentAngles inter;
  std::size_t i = 0;
  for (auto _ : state) {
    frame_angles(m[i++ % kPoses], IsbParams{}, isb, inter);
    benchmark::DoNotOptimize(isb);
    benchmark::DoNotOptimize(inter);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FrameAngles);

/// One whole frame of the per-frame API: 15 calibrated readings (random mount rotations and
/// headings) → segment poses, joint positions, tips, ISB and inter-segment angles, validity.
void BM_FrameSolverFullFrame(benchmark::State& state) {
  const Fixture& f = fixture();
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> heading(-3.0, 3.0);
  SensorMap map;
  Calibration cal;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto id = static_cast<SensorId>(100 + s);
    map.assign(id, static_cast<SegmentId>(s));
    SensorCalibration c;
    c.sensor = id;
    c.sensor_R_segment = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    c.world_R_earth = Eigen::Quaterniond(Eigen::AngleAxisd(heading(rng), Eigen::Vector3d::UnitZ()));
    cal.segments[s] = c;
  }
  const FrameSolver solver(f.model, map, cal);
  // Readings that reproduce each pose: earth_R_sensor = world_R_earthᵀ · world_R_segment · sensor_R_segmentᵀ.
  std::vector<std::array<SensorReading, kSegmentCount>> frames;
  for (std::size_t p = 0; p < kPoses; ++p) {
    const Kinematics k = forward_kinematics(f.model, f.rotations[p]);
    std::array<SensorReading, kSegmentCount> r;
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      const SensorCalibration& c = *cal.segments[s];
      const Eigen::Quaterniond world_R_segment(k.world_T_segment[s].rotation());
      r[s] = {c.sensor, (c.world_R_earth.conjugate() * world_R_segment * c.sensor_R_segment.conjugate()).normalized()};
    }
    frames.push_back(r);
  }
  SkeletonFrame out;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& r = frames[i % kPoses];
    solver.solve(static_cast<std::int64_t>(i) * 25'000'000, std::span<const SensorReading>(r.data(), r.size()), out);
    ++i;
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  if (out.measured_segments() != kSegmentCount) state.SkipWithError("frame solver did not measure every segment");
}
BENCHMARK(BM_FrameSolverFullFrame);

}  // namespace

BENCHMARK_MAIN();
