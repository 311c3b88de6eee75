#pragma once
// A fusion's calibration state on disk (`twistmocap fusion --state-dir DIR`, docs/failover.md):
// one small text file per subject, DIR/subject_<id>.calibration, rewritten on every change of
// the calibration in force so a restarted fusion tracks at once, without a new N-/T-pose.
//
//   twistmocap-calibration-state 1
//   subject 3
//   source 1                      # the fusion that computed it (not necessarily the writer)
//   sequence 2
//   stamp_ns 1766412345000000000  # when it was computed (fusion wall clock): newest wins
//   start auto|t_pose|n_pose|none
//   segment <index> <sensor> <sensor_R_segment w x y z> <world_R_earth w x y z>   (0..kSegmentCount)
//   end
//
// Doubles as %.17g: a round trip is exact. Writes are atomic (temp file in DIR, fsync, rename):
// a fusion killed mid-write leaves the previous file. No DDS here (io layer).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/core/calibration/calibration.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"

namespace twistmocap::io {

struct CalibrationState {
  std::uint32_t subject_id = 0;
  std::uint32_t source_id = 0;        ///< the fusion participant that computed the calibration
  std::uint64_t sequence_number = 0;  ///< that fusion's calibration counter for the subject
  std::int64_t stamp_ns = 0;          ///< when it was computed [ns, wall clock]
  std::optional<CalibrationStart> start;  ///< how it was started (nullopt: unknown / none)
  Calibration calibration;
};

/// The file's text (the format above).
std::string format_calibration_state(const CalibrationState& state);
/// Parses a file's text; throws InputError(source + ":line", reason) on anything malformed:
/// wrong header or version, missing or repeated field, bad number, segment index out of range,
/// non-finite or non-unit (|‖q‖ − 1| > 1e-6) quaternion, no calibrated segment, no `end`.
CalibrationState parse_calibration_state(std::string_view text, const std::string& source);

/// DIR/subject_<id>.calibration
std::filesystem::path calibration_state_path(const std::filesystem::path& dir, std::uint32_t subject_id);
/// Atomically replaces the subject's file (creates DIR if needed); throws InputError on an I/O
/// failure (the caller warns and goes on: the calibration in force is unaffected).
void write_calibration_state(const std::filesystem::path& dir, const CalibrationState& state);

/// Removes the subject's file (after a calibration reset: a restart must not bring it back);
/// a missing file is no error; throws InputError when it cannot be removed.
void remove_calibration_state(const std::filesystem::path& dir, std::uint32_t subject_id);

struct LoadedCalibrationStates {
  std::vector<CalibrationState> states;  ///< by subject id
  std::vector<std::string> warnings;     ///< one line per file ignored, with the reason
};
/// Every DIR/subject_<id>.calibration; a malformed file (or one whose subject differs from its
/// name) is skipped with a warning, never thrown. A missing DIR is no error (first start).
LoadedCalibrationStates read_calibration_states(const std::filesystem::path& dir);

}  // namespace twistmocap::io
