// twistmocap frame: one skeleton frame for a built-in pose, through the whole per-frame pipeline.
// The pose is given as ISB joint angles; the IMU readings it would produce are simulated with
// random mount rotations and heading offsets (calibrated exactly), then FrameSolver turns them
// back into segment poses, joint positions and both kinds of joint angles, and prints them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "commands.hpp"
#include "subject_options.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/lie/units.hpp"

namespace twistmocap::cli {
namespace {

struct Pose {
  const char* description;
  IsbAngles angles;
};

std::map<std::string, Pose> builtin_poses() {
  std::map<std::string, Pose> p;
  p["npose"] = {"N-pose: standing, arms at the sides, palms forward (the reference: all angles 0)", {}};
  {
    IsbAngles a;
    a.left_shoulder.elevation_deg = a.right_shoulder.elevation_deg = 90.0;  // plane 0: abduction
    p["tpose"] = {"T-pose: both arms abducted 90° in the frontal plane", a};
  }
  {
    IsbAngles a;
    a.right_knee.flexion_deg = 90.0;
    p["knee90"] = {"standing on the left leg, right knee flexed 90° (shank horizontal, backwards)", a};
  }
  {
    IsbAngles a;
    a.left_hip.flexion_deg = a.right_hip.flexion_deg = 90.0;
    a.left_knee.flexion_deg = a.right_knee.flexion_deg = 90.0;
    a.left_elbow.flexion_deg = a.right_elbow.flexion_deg = 60.0;
    p["sit"] = {"sitting: hips and knees flexed 90°, elbows 60°", a};
  }
  {
    IsbAngles a;
    a.waist.flexion_deg = 20.0;
    a.right_shoulder.plane_of_elevation_deg = 90.0;  // sagittal plane: forward flexion
    a.right_shoulder.elevation_deg = 90.0;
    a.right_elbow.flexion_deg = 30.0;
    a.right_wrist.flexion_deg = -20.0;
    p["reach"] = {"reaching forwards: trunk flexed 20°, right arm raised forwards 90°, elbow 30°", a};
  }
  {
    IsbAngles a;
    a.right_hip.flexion_deg = 25.0;
    a.right_knee.flexion_deg = 15.0;
    a.right_ankle.dorsiflexion_deg = -5.0;
    a.left_hip.flexion_deg = -10.0;
    a.left_knee.flexion_deg = 5.0;
    a.left_ankle.dorsiflexion_deg = 10.0;
    a.left_shoulder.plane_of_elevation_deg = 90.0;  // left arm swings forwards
    a.left_shoulder.elevation_deg = 15.0;
    a.right_shoulder.plane_of_elevation_deg = -90.0;  // right arm backwards
    a.right_shoulder.elevation_deg = 15.0;
    a.left_elbow.flexion_deg = a.right_elbow.flexion_deg = 20.0;
    a.waist.axial_rotation_deg = 5.0;
    p["walk"] = {"walking, right heel strike: right hip flexed 25°, left hip extended 10°, arms swinging", a};
  }
  return p;
}

Eigen::Quaterniond random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

/// Rounds away the sign of values that print as zero ("-0.000").
double clean(double v, double resolution) { return std::abs(v) < 0.5 * resolution ? 0.0 : v; }
Eigen::Vector3d clean(const Eigen::Vector3d& v) {
  return {clean(v.x(), 1e-3), clean(v.y(), 1e-3), clean(v.z(), 1e-3)};
}

const char* mark(Validity v) {
  switch (v) {
    case Validity::Measured: return "measured";
    case Validity::InferredFromParent: return "inferred";
    case Validity::Invalid: return "INVALID";
  }
  return "?";
}

struct FrameOptions {
  std::string pose = "npose";
  SubjectOptions subject;
  double facing_deg = 0.0;
  unsigned seed = 1;
  std::vector<std::string> drop;
  std::vector<std::string> corrupt;
};

int run_frame(const FrameOptions& o) {
  const auto poses = builtin_poses();
  const Pose& pose = poses.at(o.pose);
  const auto [model, sensors] = load_subject(o.subject);

  // Random mounts and heading offsets, calibrated exactly: the output must not depend on them.
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  Calibration calibration;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto id = sensors.sensor_on(static_cast<SegmentId>(s));
    if (!id) continue;
    calibration.segments[s] = SensorCalibration{
        *id, random_rotation(rng), Eigen::Quaterniond(Eigen::AngleAxisd(heading(rng), Eigen::Vector3d::UnitZ()))};
  }

  // The readings the IMUs would report: earth_R_sensor = world_R_earthᵀ · world_R_segment · sensor_R_segmentᵀ.
  const JointRotations parent_R_child = isb_pose(pose.angles);
  std::array<Eigen::Quaterniond, kSegmentCount> world_R;
  world_R[0] = Eigen::Quaterniond(Eigen::AngleAxisd(o.facing_deg * kRadPerDeg, Eigen::Vector3d::UnitZ()));
  for (JointId j : model.order) world_R[index(child(j))] = world_R[index(model.joint(j).parent)] * parent_R_child[index(j)];
  std::vector<SensorReading> readings;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto& c = calibration.segments[s];
    const std::string seg_name(name(static_cast<SegmentId>(s)));
    if (!c || std::find(o.drop.begin(), o.drop.end(), seg_name) != o.drop.end()) continue;
    Eigen::Quaterniond q = c->world_R_earth.conjugate() * world_R[s] * c->sensor_R_segment.conjugate();
    if (std::find(o.corrupt.begin(), o.corrupt.end(), seg_name) != o.corrupt.end())
      q.x() = std::numeric_limits<double>::quiet_NaN();
    readings.push_back({c->sensor, q});
  }

  const FrameSolver solver(model, sensors, calibration);
  const SkeletonFrame f = solver.solve(0, readings);

  fmt::print("twistmocap frame — pose \"{}\": {}\n", o.pose, pose.description);
  fmt::print("subject {}, height {:.2f} m; {} sensors mapped, {} readings (random mounts, exact calibration)\n",
             model.subject.empty() ? "(default)" : model.subject, model.height_m, sensors.size(), readings.size());
  fmt::print("measured segments {}/{}; rejected inputs: {}\n", f.measured_segments(), kSegmentCount,
             f.rejected.total());
  for (const auto& r : f.rejected.view()) fmt::print("  sensor {}: {}\n", r.sensor, to_string(r.reason));

  fmt::print("\nSegments — world frame: x forward, y left, z up [m]; origin at the proximal joint (pelvis: root)\n");
  fmt::print("{:<16} {:>8} {:>8} {:>8}  {:>7} {:<22} {:>8} {:>8} {:>8}  {:<9} {}\n", "segment", "x", "y", "z", "rot°",
             "about axis", "tip x", "tip y", "tip z", "validity", "reason");
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const SegmentState& st = f.segments[s];
    const Eigen::AngleAxisd aa(st.world_T_segment.rotation());
    const Eigen::Vector3d p = clean(st.world_T_segment.translation()), t = clean(f.segment_tip[s]);
    const Eigen::Vector3d ax = aa.angle() < 1e-9 ? Eigen::Vector3d::Zero() : clean(aa.axis());
    const std::string axis = fmt::format("[{:+.3f} {:+.3f} {:+.3f}]", ax.x(), ax.y(), ax.z());
    fmt::print("{:<16} {:8.3f} {:8.3f} {:8.3f}  {:7.1f} {:<22} {:8.3f} {:8.3f} {:8.3f}  {:<9} {}\n",
               name(static_cast<SegmentId>(s)), p.x(), p.y(), p.z(), clean(aa.angle() * kDegPerRad, 0.1), axis, t.x(),
               t.y(), t.z(), mark(st.validity), st.reason == Reason::Ok ? std::string_view{} : to_string(st.reason));
  }

  fmt::print("\nJoint centres [m]\n{:<16} {:>8} {:>8} {:>8}  {}\n", "joint", "x", "y", "z", "validity");
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d p = clean(f.joint_position[j]);
    fmt::print("{:<16} {:8.3f} {:8.3f} {:8.3f}  {}\n", name(static_cast<JointId>(j)), p.x(), p.y(), p.z(),
               mark(f.joint_position_validity[j]));
  }

  fmt::print("\nJoint angles [deg] — ISB (Wu 2002/2005; knee Grood & Suntay), 0 in the N-pose, each named by its\n"
             "positive direction; inter-segment = angle between the segments' long axes (paper §IV)\n");
  fmt::print("{:<16} {:<28}{:<28}{:<28} {:>9}  {}\n", "joint", "ISB angle 1", "ISB angle 2", "ISB angle 3", "inter-seg",
             "validity");
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    const IsbJointView v = isb_joint(f.isb, jid);
    const bool known = f.angles_validity(jid) != Validity::Invalid;  // invalid angles are not printed
    std::string isb;
    for (int k = 0; k < 3; ++k) {
      if (known) isb += fmt::format("{:<19}{:7.1f}  ", v.names[k], clean(v.deg[k], 0.1));
      else isb += fmt::format("{:<19}{:>7}  ", v.names[k], "-");
    }
    std::string inter;
    if (const double* d = inter_segment_angle(f.inter_segment, jid)) inter = known ? fmt::format("{:.1f}", clean(*d, 0.1)) : "-";
    const char* lock = !(known && v.gimbal_lock) ? ""
                       : jid == JointId::LeftShoulder || jid == JointId::RightShoulder
                           ? "  (gimbal lock: plane of elevation undefined, set 0)"
                           : "  (gimbal lock: third angle set 0)";
    fmt::print("{:<16} {}{:>9}  {}{}\n", name(jid), isb, inter, mark(f.angles_validity(jid)), lock);
  }
  return 0;
}

}  // namespace

void register_frame(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "frame",
      "Compute and print one skeleton frame for a built-in pose: the pose's IMU readings are simulated "
      "(random mounts, exact calibration) and solved back into segment poses, joint positions and "
      "joint angles (ISB and inter-segment)");
  auto o = std::make_shared<FrameOptions>();
  std::vector<std::string> pose_names, segment_names;
  for (const auto& [k, v] : builtin_poses()) pose_names.push_back(k);
  for (auto n : kSegmentNames) segment_names.emplace_back(n);
  std::string pose_help = "Built-in pose:";
  for (const auto& [k, v] : builtin_poses()) pose_help += "\n  " + k + ": " + v.description;
  sub->add_option("--pose", o->pose, pose_help)->check(CLI::IsMember(pose_names))->capture_default_str();
  add_subject_options(*sub, o->subject);
  sub->add_option("--facing", o->facing_deg, "Subject's facing, degrees about the vertical from the world x axis")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Seed of the random mount rotations and heading offsets")->capture_default_str();
  sub->add_option("--drop", o->drop, "Leave out this segment's reading (repeatable): it is inferred from its parent")
      ->check(CLI::IsMember(segment_names));
  sub->add_option("--corrupt", o->corrupt, "Send a NaN quaternion for this segment (repeatable): it is flagged")
      ->check(CLI::IsMember(segment_names));
  sub->callback([o, &exit_code] { exit_code = run_frame(*o); });
}

}  // namespace twistmocap::cli
