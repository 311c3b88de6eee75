#pragma once
// The skeleton stream as CSV (docs/file-formats.md): one line per frame with every segment's pose
// and validity, the joint positions and both kinds of joint angles. One writer for every file of
// this kind: `process` writes it as its estimate, `simulate` as the ground truth (truth.csv), and
// `echo --record` as the recording of a live stream (with the optional column groups below), so
// `evaluate` reads all of them.
//
// Columns, in this order (optional groups in [ ]):
//   t_ns, calibration_phase (1: frame lies in the calibration phase, 0 otherwise)
//   [stream: subject_id, source_id, frame_sequence, first_sample_publish_stamp_ns,
//            fusion_publish_stamp_ns, receive_ns, latency_ns, fusion_state]
//   per segment s:  s_qw, s_qx, s_qy, s_qz (world_R_segment, order w,x,y,z), s_x_m, s_y_m, s_z_m
//                   (segment origin = proximal joint centre, world frame), s_validity [stream: s_stale]
//   per joint j:    j_x_m, j_y_m, j_z_m (joint centre, world frame)
//   per joint j:    j_<isb angle 1..3>_deg (isb_joint() names), j_gimbal_lock (0/1), j_angle_validity
//                   [twist: j_twist_deg]
//   per inter-segment joint j: j_inter_segment_deg
// Validity codes: 0 measured, 1 inferred from parent, 2 invalid (skeleton_frame.hpp).

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap::io {

/// The optional column groups; the offline files (process, truth.csv) have none.
struct SkeletonCsvColumns {
  /// The live-stream columns: who produced the frame, when it was published and received, the
  /// fusion state, and per segment whether its sensor missed the frame (echo --record).
  bool stream = false;
  /// Per joint the angle of its rotation parent_R_child = exp(θ ω̂), θ ∈ [0°, 180°] (paper §III).
  bool twist = false;
};

/// The fields of the stream group.
struct SkeletonCsvStream {
  std::uint32_t subject_id = 0;
  std::uint32_t source_id = 0;
  std::uint64_t frame_sequence = 0;
  std::int64_t first_sample_publish_stamp_ns = 0;
  std::int64_t fusion_publish_stamp_ns = 0;
  std::int64_t receive_ns = 0;      ///< latency_ns = receive_ns − first_sample_publish_stamp_ns
  std::string_view fusion_state;    ///< e.g. "tracking"; must outlive the row
};

/// One line of the file, in the file's own terms: filled from a SkeletonFrame
/// (skeleton_csv_row below) or from a received Skeleton message (the echo node).
struct SkeletonCsvRow {
  struct Segment {
    Eigen::Quaterniond world_R_segment = Eigen::Quaterniond::Identity();
    Eigen::Vector3d world_p_segment = Eigen::Vector3d::Zero();
    Validity validity = Validity::Invalid;
    bool stale = false;  ///< stream group only
  };
  struct Joint {
    std::array<double, 3> isb_deg{};  ///< in the joint's sequence order (isb_joint())
    bool gimbal_lock = false;
    Validity angle_validity = Validity::Invalid;
    double twist_deg = 0.0;  ///< twist group only
  };
  std::int64_t t_ns = 0;
  bool calibration_phase = false;
  SkeletonCsvStream stream;  ///< stream group only
  std::array<Segment, kSegmentCount> segments{};
  std::array<Eigen::Vector3d, kJointCount> joint_position{};
  std::array<Joint, kJointCount> joints{};
  std::array<double, kInterSegmentJoints.size()> inter_segment_deg{};  ///< in kInterSegmentJoints order
};

/// The row of a solved frame (the stream fields stay empty).
SkeletonCsvRow skeleton_csv_row(const SkeletonFrame& frame, bool calibration_phase);

/// The header line (without newline).
std::string skeleton_csv_header(const SkeletonCsvColumns& columns = {});
/// Appends one row as a line (with newline), with the columns of skeleton_csv_header(columns).
void append_skeleton_csv_row(std::string& out, const SkeletonCsvRow& row, const SkeletonCsvColumns& columns = {});
/// Appends one frame as a line of the offline file (no optional columns).
void append_skeleton_csv_row(std::string& out, const SkeletonFrame& frame, bool calibration_phase);
/// Header plus one line per frame; frames with stamp_ns ≤ calibration_end_ns get calibration_phase 1.
std::string format_skeleton_csv(const std::vector<SkeletonFrame>& frames, std::int64_t calibration_end_ns);

/// One angle column of the skeleton CSV.
struct AngleColumn {
  std::string name;     ///< column name, e.g. "left_knee_flexion_deg", "left_knee_inter_segment_deg"
  JointId joint;
  bool inter_segment;   ///< false: an ISB angle
  int component;        ///< ISB: 0..2 in sequence order; inter-segment: 0
};
/// All angle columns in file order: 42 ISB angles, then the 6 inter-segment angles.
const std::vector<AngleColumn>& skeleton_angle_columns();

/// The angles of a skeleton CSV, as read back for evaluation.
struct AngleTable {
  std::vector<std::int64_t> t_ns;
  std::vector<bool> calibration_phase;
  /// values[c][row] for skeleton_angle_columns()[c]; NaN where the file's angle validity of the
  /// joint is not 0 (measured).
  std::vector<std::vector<double>> values;
  /// gimbal_lock[j][row] per joint index.
  std::vector<std::vector<bool>> gimbal_lock;
};

/// Reads the t_ns, calibration_phase, angle, gimbal-lock and angle-validity columns (other columns
/// are ignored). Throws InputError("<file>:<line>", ...) for missing columns, bad numbers and
/// stamps that do not increase.
AngleTable parse_skeleton_angles(std::string text, const std::string& source);
AngleTable read_skeleton_angles(const std::string& path);

/// Every row of a skeleton CSV in full (the offline file or `echo --record`'s: of the stream group,
/// subject_id, source_id, frame_sequence and the segments' stale flags are read, fusion_state is
/// not; unknown columns are ignored). Throws InputError ("<file>:<line>", ...) for missing columns,
/// bad numbers, validity codes other than 0–2 and stamps that do not increase (per subject_id,
/// when the file has that column: a recording may hold several subjects).
std::vector<SkeletonCsvRow> parse_skeleton_rows(std::string text, const std::string& source);
std::vector<SkeletonCsvRow> read_skeleton_rows(const std::string& path);

/// The skeleton frame of a row, for the exporters: segment poses, validities, joint positions and
/// both kinds of angle as in the file; parent_R_child = world_R_parentᵀ · world_R_child; position
/// validities the worst along the chain from the root. Segment tips are not in the file: they stay
/// zero and Invalid.
SkeletonFrame skeleton_frame_from_row(const SkeletonCsvRow& row);

}  // namespace twistmocap::io
