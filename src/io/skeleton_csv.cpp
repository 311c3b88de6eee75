// Skeleton-stream CSV (skeleton_csv.hpp, docs/file-formats.md).

#include "twistmocap/io/skeleton_csv.hpp"

#include <limits>
#include <map>
#include <optional>

#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/lie/so3.hpp"
#include "twistmocap/core/lie/units.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/error.hpp"

namespace twistmocap::io {

namespace {

int code(Validity v) { return static_cast<int>(v); }

std::vector<AngleColumn> make_angle_columns() {
  std::vector<AngleColumn> cols;
  const IsbAngles zero{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    const IsbJointView v = isb_joint(zero, jid);
    for (int c = 0; c < 3; ++c) {
      std::string n(name(jid));
      n.append("_").append(v.names[static_cast<std::size_t>(c)]).append("_deg");
      cols.push_back({std::move(n), jid, false, c});
    }
  }
  for (const JointId j : kInterSegmentJoints)
    cols.push_back({std::string(name(j)).append("_inter_segment_deg"), j, true, 0});
  return cols;
}

}  // namespace

const std::vector<AngleColumn>& skeleton_angle_columns() {
  static const std::vector<AngleColumn> cols = make_angle_columns();
  return cols;
}

SkeletonCsvRow skeleton_csv_row(const SkeletonFrame& f, bool calibration_phase) {
  SkeletonCsvRow r;
  r.t_ns = f.stamp_ns;
  r.calibration_phase = calibration_phase;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    r.segments[s].world_R_segment = Eigen::Quaterniond(f.segments[s].world_T_segment.rotation());
    r.segments[s].world_p_segment = f.segments[s].world_T_segment.translation();
    r.segments[s].validity = f.segments[s].validity;
  }
  r.joint_position = f.joint_position;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const IsbJointView v = isb_joint(f.isb, static_cast<JointId>(j));
    r.joints[j].isb_deg = v.deg;
    r.joints[j].gimbal_lock = v.gimbal_lock;
    r.joints[j].angle_validity = f.angle_validity[j];
    r.joints[j].twist_deg = axis_angle(f.parent_R_child[j]).theta * kDegPerRad;
  }
  for (std::size_t k = 0; k < kInterSegmentJoints.size(); ++k)
    r.inter_segment_deg[k] = *inter_segment_angle(f.inter_segment, kInterSegmentJoints[k]);
  return r;
}

std::string skeleton_csv_header(const SkeletonCsvColumns& columns) {
  // Appended piecewise: `h += "," + a + b` trips GCC 12's -Wrestrict false positive (PR 105329).
  std::string h = "t_ns,calibration_phase";
  const auto col = [&h](std::string_view a, std::string_view b) {
    h += ',';
    h.append(a);
    h.append(b);
  };
  if (columns.stream)
    for (const char* c : {"subject_id", "source_id", "frame_sequence", "first_sample_publish_stamp_ns",
                          "fusion_publish_stamp_ns", "receive_ns", "latency_ns", "fusion_state"})
      col(c, "");
  for (const auto s : kSegmentNames) {
    for (const char* c : {"_qw", "_qx", "_qy", "_qz", "_x_m", "_y_m", "_z_m", "_validity"}) col(s, c);
    if (columns.stream) col(s, "_stale");
  }
  for (const auto j : kJointNames)
    for (const char* c : {"_x_m", "_y_m", "_z_m"}) col(j, c);
  const auto& cols = skeleton_angle_columns();
  for (std::size_t j = 0; j < kJointCount; ++j) {
    for (std::size_t c = 0; c < 3; ++c) col(cols[j * 3 + c].name, "");
    col(kJointNames[j], "_gimbal_lock");
    col(kJointNames[j], "_angle_validity");
    if (columns.twist) col(kJointNames[j], "_twist_deg");
  }
  for (std::size_t k = 3 * kJointCount; k < cols.size(); ++k) col(cols[k].name, "");
  return h;
}

void append_skeleton_csv_row(std::string& out, const SkeletonCsvRow& r, const SkeletonCsvColumns& columns) {
  const auto number = [&out](double v) {
    out += ',';
    append_number(out, v);
  };
  const auto integer = [&out](std::int64_t v) {
    out += ',';
    append_integer(out, v);
  };
  append_integer(out, r.t_ns);
  out += r.calibration_phase ? ",1" : ",0";
  if (columns.stream) {
    const SkeletonCsvStream& st = r.stream;
    integer(st.subject_id);
    integer(st.source_id);
    integer(static_cast<std::int64_t>(st.frame_sequence));
    integer(st.first_sample_publish_stamp_ns);
    integer(st.fusion_publish_stamp_ns);
    integer(st.receive_ns);
    integer(st.receive_ns - st.first_sample_publish_stamp_ns);
    out += ',';
    out += st.fusion_state;
  }
  for (const auto& s : r.segments) {
    const Eigen::Quaterniond& q = s.world_R_segment;
    const Eigen::Vector3d& p = s.world_p_segment;
    for (double v : {q.w(), q.x(), q.y(), q.z(), p.x(), p.y(), p.z()}) number(v);
    integer(code(s.validity));
    if (columns.stream) out += s.stale ? ",1" : ",0";
  }
  for (const auto& p : r.joint_position)
    for (int k = 0; k < 3; ++k) number(p[k]);
  for (const auto& j : r.joints) {
    for (double d : j.isb_deg) number(d);
    out += j.gimbal_lock ? ",1" : ",0";
    integer(code(j.angle_validity));
    if (columns.twist) number(j.twist_deg);
  }
  for (double d : r.inter_segment_deg) number(d);
  out += '\n';
}

void append_skeleton_csv_row(std::string& out, const SkeletonFrame& f, bool calibration_phase) {
  append_skeleton_csv_row(out, skeleton_csv_row(f, calibration_phase));
}

std::string format_skeleton_csv(const std::vector<SkeletonFrame>& frames, std::int64_t calibration_end_ns) {
  std::string out = skeleton_csv_header();
  out += '\n';
  out.reserve(out.size() + frames.size() * 6000);  // ≈ 240 numbers of ≤ 24 characters
  for (const auto& f : frames) append_skeleton_csv_row(out, f, f.stamp_ns <= calibration_end_ns);
  return out;
}

AngleTable parse_skeleton_angles(std::string text, const std::string& source) {
  CsvReader r(std::move(text), source);
  const auto& cols = skeleton_angle_columns();
  const std::size_t ct = r.require("t_ns");
  const auto ccal = r.column("calibration_phase");
  std::vector<std::size_t> cv(cols.size());
  for (std::size_t k = 0; k < cols.size(); ++k) cv[k] = r.require(cols[k].name);
  std::vector<std::optional<std::size_t>> clock(kJointCount), cvalid(kJointCount);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    clock[j] = r.column(std::string(kJointNames[j]) + "_gimbal_lock");
    cvalid[j] = r.column(std::string(kJointNames[j]) + "_angle_validity");
  }
  AngleTable t;
  t.values.resize(cols.size());
  t.gimbal_lock.resize(kJointCount);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::array<bool, kJointCount> valid{};
  while (r.next()) {
    const std::int64_t stamp = r.integer(ct);
    if (!t.t_ns.empty() && stamp <= t.t_ns.back())
      throw InputError(r.where(), "t_ns " + std::to_string(stamp) + " is not after the previous frame's");
    t.t_ns.push_back(stamp);
    t.calibration_phase.push_back(ccal && r.integer(*ccal) != 0);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      valid[j] = !cvalid[j] || r.integer(*cvalid[j]) == 0;
      t.gimbal_lock[j].push_back(clock[j] && r.integer(*clock[j]) != 0);
    }
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const double v = r.number(cv[k]);
      t.values[k].push_back(valid[index(cols[k].joint)] ? v : nan);
    }
  }
  if (t.t_ns.empty()) throw InputError(source, "no frames in the file");
  return t;
}

AngleTable read_skeleton_angles(const std::string& path) { return parse_skeleton_angles(read_text_file(path), path); }

namespace {

Validity validity_field(const CsvReader& r, std::size_t c) {
  const std::int64_t v = r.integer(c);
  if (v < 0 || v > 2)
    throw InputError(r.where(), "column '" + r.columns()[c] + "': validity " + std::to_string(v) + " is not 0, 1 or 2");
  return static_cast<Validity>(v);
}

template <class T>
void assign(T& t, double T::*m0, double T::*m1, double T::*m2, const std::array<double, 3>& d, bool lock) {
  t.*m0 = d[0];
  t.*m1 = d[1];
  t.*m2 = d[2];
  t.gimbal_lock = lock;
}

// The angles of one joint back into their struct (the inverse of isb_joint()).
void set_isb(IsbAngles& a, JointId j, const std::array<double, 3>& d, bool lock) {
  const auto zxy = [&](auto& t, auto m0, auto m1, auto m2) { assign(t, m0, m1, m2, d, lock); };
  switch (j) {
    case JointId::Waist: zxy(a.waist, &SpineAngles::flexion_deg, &SpineAngles::lateral_bending_deg, &SpineAngles::axial_rotation_deg); break;
    case JointId::Neck: zxy(a.neck, &SpineAngles::flexion_deg, &SpineAngles::lateral_bending_deg, &SpineAngles::axial_rotation_deg); break;
    case JointId::LeftShoulder:
    case JointId::RightShoulder:
      zxy(j == JointId::LeftShoulder ? a.left_shoulder : a.right_shoulder, &ShoulderAngles::plane_of_elevation_deg,
          &ShoulderAngles::elevation_deg, &ShoulderAngles::internal_rotation_deg);
      break;
    case JointId::LeftElbow:
    case JointId::RightElbow:
      zxy(j == JointId::LeftElbow ? a.left_elbow : a.right_elbow, &ElbowAngles::flexion_deg, &ElbowAngles::varus_deg,
          &ElbowAngles::pronation_deg);
      break;
    case JointId::LeftWrist:
    case JointId::RightWrist:
      zxy(j == JointId::LeftWrist ? a.left_wrist : a.right_wrist, &WristAngles::flexion_deg,
          &WristAngles::ulnar_deviation_deg, &WristAngles::pronation_deg);
      break;
    case JointId::LeftHip:
    case JointId::RightHip:
      zxy(j == JointId::LeftHip ? a.left_hip : a.right_hip, &HipAngles::flexion_deg, &HipAngles::adduction_deg,
          &HipAngles::internal_rotation_deg);
      break;
    case JointId::LeftKnee:
    case JointId::RightKnee:
      zxy(j == JointId::LeftKnee ? a.left_knee : a.right_knee, &KneeAngles::flexion_deg, &KneeAngles::varus_deg,
          &KneeAngles::internal_rotation_deg);
      break;
    case JointId::LeftAnkle:
    case JointId::RightAnkle:
      zxy(j == JointId::LeftAnkle ? a.left_ankle : a.right_ankle, &AnkleAngles::dorsiflexion_deg,
          &AnkleAngles::inversion_deg, &AnkleAngles::internal_rotation_deg);
      break;
  }
}

}  // namespace

std::vector<SkeletonCsvRow> parse_skeleton_rows(std::string text, const std::string& source) {
  CsvReader r(std::move(text), source);
  const std::size_t ct = r.require("t_ns");
  const auto ccal = r.column("calibration_phase");
  struct SegmentColumns {
    std::array<std::size_t, 7> pose;  // qw qx qy qz x y z
    std::size_t validity;
    std::optional<std::size_t> stale;
  };
  std::array<SegmentColumns, kSegmentCount> cs{};
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const std::string n(kSegmentNames[s]);
    std::size_t k = 0;
    for (const char* c : {"_qw", "_qx", "_qy", "_qz", "_x_m", "_y_m", "_z_m"}) cs[s].pose[k++] = r.require(n + c);
    cs[s].validity = r.require(n + "_validity");
    cs[s].stale = r.column(n + "_stale");
  }
  std::array<std::array<std::size_t, 3>, kJointCount> cp{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const std::string n(kJointNames[j]);
    cp[j] = {r.require(n + "_x_m"), r.require(n + "_y_m"), r.require(n + "_z_m")};
  }
  const auto& cols = skeleton_angle_columns();
  std::vector<std::size_t> cv(cols.size());
  for (std::size_t k = 0; k < cols.size(); ++k) cv[k] = r.require(cols[k].name);
  std::array<std::size_t, kJointCount> clock{}, cvalid{};
  std::array<std::optional<std::size_t>, kJointCount> ctwist{};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const std::string n(kJointNames[j]);
    clock[j] = r.require(n + "_gimbal_lock");
    cvalid[j] = r.require(n + "_angle_validity");
    ctwist[j] = r.column(n + "_twist_deg");
  }
  // A live recording may hold several subjects: stamps increase per subject.
  const auto csubject = r.column("subject_id"), csource = r.column("source_id"), cseq = r.column("frame_sequence");
  std::map<std::uint32_t, std::int64_t> last_stamp;
  std::vector<SkeletonCsvRow> rows;
  while (r.next()) {
    SkeletonCsvRow row;
    row.t_ns = r.integer(ct);
    if (csubject) row.stream.subject_id = static_cast<std::uint32_t>(r.integer(*csubject));
    if (csource) row.stream.source_id = static_cast<std::uint32_t>(r.integer(*csource));
    if (cseq) row.stream.frame_sequence = static_cast<std::uint64_t>(r.integer(*cseq));
    const auto [last, first] = last_stamp.try_emplace(row.stream.subject_id, row.t_ns);
    if (!first && row.t_ns <= last->second)
      throw InputError(r.where(), "t_ns " + std::to_string(row.t_ns) + " is not after the previous frame's" +
                                      (csubject ? " of subject " + std::to_string(row.stream.subject_id) : ""));
    last->second = row.t_ns;
    row.calibration_phase = ccal && r.integer(*ccal) != 0;
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      auto& seg = row.segments[s];
      const auto& c = cs[s].pose;
      seg.world_R_segment = Eigen::Quaterniond(r.number(c[0]), r.number(c[1]), r.number(c[2]), r.number(c[3]));
      seg.world_p_segment = {r.number(c[4]), r.number(c[5]), r.number(c[6])};
      seg.validity = validity_field(r, cs[s].validity);
      seg.stale = cs[s].stale && r.integer(*cs[s].stale) != 0;
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      row.joint_position[j] = {r.number(cp[j][0]), r.number(cp[j][1]), r.number(cp[j][2])};
      auto& jt = row.joints[j];
      for (std::size_t c = 0; c < 3; ++c) jt.isb_deg[c] = r.number(cv[3 * j + c]);
      jt.gimbal_lock = r.integer(clock[j]) != 0;
      jt.angle_validity = validity_field(r, cvalid[j]);
      if (ctwist[j]) jt.twist_deg = r.number(*ctwist[j]);
    }
    for (std::size_t k = 0; k < kInterSegmentJoints.size(); ++k)
      row.inter_segment_deg[k] = r.number(cv[3 * kJointCount + k]);
    rows.push_back(row);
  }
  if (rows.empty()) throw InputError(source, "no frames in the file");
  return rows;
}

std::vector<SkeletonCsvRow> read_skeleton_rows(const std::string& path) {
  return parse_skeleton_rows(read_text_file(path), path);
}

SkeletonFrame skeleton_frame_from_row(const SkeletonCsvRow& row) {
  SkeletonFrame f;
  f.stamp_ns = row.t_ns;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const auto& seg = row.segments[s];
    // The file's quaternions are unit to its precision; normalise so products stay rotations.
    f.segments[s].world_T_segment = SE3(seg.world_R_segment.normalized().toRotationMatrix(), seg.world_p_segment);
    f.segments[s].validity = seg.validity;
    f.segments[s].reason = seg.validity == Validity::Measured ? Reason::Ok : Reason::NoReading;
    f.segment_tip_validity[s] = Validity::Invalid;
    f.segment_tip[s].setZero();
  }
  f.segments[0].position_validity = f.segments[0].validity;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto jid = static_cast<JointId>(j);
    const auto& parent_state = f.segments[index(parent(jid))];
    auto& child_state = f.segments[index(child(jid))];
    const Eigen::Quaterniond world_R_parent(parent_state.world_T_segment.rotation());
    const Eigen::Quaterniond world_R_child(child_state.world_T_segment.rotation());
    f.parent_R_child[j] = (world_R_parent.conjugate() * world_R_child).normalized();
    f.joint_position[j] = row.joint_position[j];
    // Kinematic order: every parent's position validity is set before its children's.
    // The child's origin hangs off the parent's pose.
    f.joint_position_validity[j] = worst(parent_state.position_validity, parent_state.validity);
    child_state.position_validity = f.joint_position_validity[j];
    const auto& jt = row.joints[j];
    set_isb(f.isb, jid, jt.isb_deg, jt.gimbal_lock);
    f.angle_validity[j] = jt.angle_validity;
  }
  for (std::size_t k = 0; k < kInterSegmentJoints.size(); ++k)
    // Points into f.inter_segment, which is ours to write.
    *const_cast<double*>(inter_segment_angle(f.inter_segment, kInterSegmentJoints[k])) = row.inter_segment_deg[k];
  return f;
}

}  // namespace twistmocap::io
