#pragma once
// The skeleton stream as CSV (docs/file-formats.md): one line per frame with every segment's pose
// and validity, the joint positions and both kinds of joint angles. `process` writes it as its
// estimate and `simulate` as the ground truth (truth.csv), so `evaluate` reads one format.
//
// Columns, in this order:
//   t_ns, calibration_phase (1: frame lies in the calibration phase, 0 otherwise)
//   per segment s:  s_qw, s_qx, s_qy, s_qz (world_R_segment, order w,x,y,z), s_x_m, s_y_m, s_z_m
//                   (segment origin = proximal joint centre, world frame), s_validity
//   per joint j:    j_x_m, j_y_m, j_z_m (joint centre, world frame)
//   per joint j:    j_<isb angle 1..3>_deg (isb_joint() names), j_gimbal_lock (0/1), j_angle_validity
//   per inter-segment joint j: j_inter_segment_deg
// Validity codes: 0 measured, 1 inferred from parent, 2 invalid (skeleton_frame.hpp).

#include <cstdint>
#include <string>
#include <vector>

#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap::io {

/// The header line (without newline).
std::string skeleton_csv_header();
/// Appends one frame as a line (with newline).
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

}  // namespace twistmocap::io
