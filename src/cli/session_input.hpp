#pragma once
// `process SESSION.mcap`: a recorded session (nodes/session.hpp) as the offline pipeline's
// input — one subject's QuaternionStream per sensor (RawStream too when every sample carries
// gyro/acc/mag), the recorded Calibration, the body model and sensor map from the session
// record — and the one way to reproduce the live skeletons exactly (docs/recording.md):
//
//   --calibration recorded (the default when the session holds a calibration of the subject):
//     frames on the live fusion's grid (k / frame_rate from the epoch, as FrameAssembler sets
//     it), each sensor read at the frame time by the live FrameAssembler itself (the same slerp
//     between the same bracketing samples), solved by FrameSolver with the recorded calibration
//     — the live fusion's own steps, without its clock. A live frame that was complete (every
//     reading interpolated) is then reproduced to rounding (≤ 1e-9), which `process` checks
//     against the recorded Skeleton messages and prints.
//   --calibration poses: the offline pipeline as for CSV input (still N-pose + T-pose found in
//     the data, every frame solved with it).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "exports.hpp"
#include "subject_options.hpp"
#include "twistmocap/core/assembly/frame_assembler.hpp"
#include "twistmocap/core/calibration/calibration.hpp"
#include "twistmocap/core/frame/frame_solver.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/nodes/session.hpp"

namespace twistmocap::cli {

/// True when the file starts with the MCAP magic.
bool is_session_file(const std::string& path);

struct SessionInput {
  std::uint32_t subject_id = 0;
  std::optional<nodes::SessionMetadata> metadata;
  std::map<std::uint32_t, std::vector<bus::ImuSample>> samples;  ///< per sensor, in sequence order
  std::vector<QuaternionStream> quaternions;                     ///< per sensor
  std::vector<RawStream> raw;  ///< per sensor whose every sample has gyro, acc and mag (else empty)
  std::optional<bus::Calibration> calibration;  ///< the last recorded one of the subject that calibrated something
  std::vector<bus::Skeleton> live_skeletons;    ///< the recorded skeletons of the subject, in file order
  bool truncated = false;
  std::string truncation_reason;
};

/// Reads the session and picks the subject: `subject` if given, else the only one (io::InputError
/// when there are several, or none).
SessionInput load_session_input(const std::string& path, std::optional<std::uint32_t> subject);

/// The body model (--height, --body, else the session record's YAML, else 1.75 m) and the sensor
/// map (--sensors, else the record's, else ids 1–15).
Subject session_subject(const SessionInput& in, const SubjectOptions& o, const std::string& path);

/// A Calibration message as core's Calibration: the segments whose status is Calibrated.
Calibration to_core(const bus::Calibration& c);

/// Frames solved with a given calibration at the live grid (see above), in time order; the flag
/// says whether the frame was complete (every sensor interpolated). Returns the frame count.
std::size_t solve_recorded(const BodyModel& model, const SensorMap& map, const Calibration& calibration,
                           const std::map<std::uint32_t, std::vector<bus::ImuSample>>& samples,
                           const FrameAssemblerParams& assembler, const FrameSolverParams& solver,
                           const std::function<void(const SkeletonFrame&, bool complete)>& sink);

/// Solved frames against the recorded live Skeletons that are fully valid: calibrated with the
/// given calibration in force (its stamp_ns ≤ the frame's fusion_publish_stamp_ns), every segment
/// valid and fresh, every joint's angles valid, every reading interpolated
/// (oldest_sensor_stamp_ns ≥ frame_stamp_ns). Feed frames in time order.
class LiveComparison {
 public:
  LiveComparison(const std::vector<bus::Skeleton>& live, const bus::Calibration& calibration);
  void add(const SkeletonFrame& frame);
  std::size_t eligible() const { return live_.size(); }
  std::size_t compared() const { return compared_; }
  double max_pose_diff() const { return max_pose_; }     ///< positions [m] and quaternion components
  double max_angle_diff_deg() const { return max_angle_; }  ///< ISB, inter-segment, twist angles [deg]

 private:
  std::vector<bus::Skeleton> live_;  ///< eligible, by frame stamp
  std::size_t next_ = 0, compared_ = 0;
  double max_pose_ = 0.0, max_angle_ = 0.0;
};

/// `process` on a session file: the options `process` adds for it.
struct SessionProcessOptions {
  std::optional<std::uint32_t> subject_id;
  std::string calibration;  ///< "recorded" | "poses" | empty: recorded when the session has one
};
void add_session_process_options(CLI::App& cmd, SessionProcessOptions& o);

/// The whole `process SESSION --out CSV`; returns the exit status.
int run_process_session(const std::string& path, const std::string& out, const SubjectOptions& subject,
                        const OfflinePipelineParams& params, bool want_raw, const SessionProcessOptions& o,
                        const ExportOptions& exports, bool quiet);

}  // namespace twistmocap::cli
