#pragma once
// Core fusion values ⇄ bus messages: pure functions, one place for every mapping between the
// core enums and their wire counterparts (FusionState, CalibrationStart ↔ CalibrationPose,
// SegmentCalibrationStatus, commands). The fusion node calls these and nothing else converts.

#include <compare>
#include <cstdint>
#include <optional>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"
#include "twistmocap/io/calibration_state.hpp"

namespace twistmocap::nodes {

/// Who is publishing: the fusion participant's source id and the subject.
struct MessageOrigin {
  std::uint32_t subject_id = 0;
  std::uint32_t source_id = 0;
};

bus::FusionState to_message(FusionState s);
/// nullopt (no calibration) → None; Auto → AutoStill.
bus::CalibrationPose to_message(std::optional<CalibrationStart> s);
/// Pending, Calibrated and Failed are what the wire distinguishes; every failure reason of the
/// calibrator is Failed there (the report's problems say which).
bus::SegmentCalibrationStatus to_message(SegmentCalibrationStatus s);

OrientationSample from_message(const bus::ImuSample& m);
/// nullopt for CommandKind::None (nothing to do).
std::optional<FusionCommand> from_message(const bus::Command& c);

/// A released frame as a Skeleton (every field overwritten; fusion_publish_stamp_ns left 0 for
/// the writer to set at write time). No allocation.
void to_message(const FusedFrame& frame, const MessageOrigin& origin, bus::Skeleton& out);
/// The calibration in force (or its absence after a reset), with the report's per-segment
/// status when the calibration came from a completed procedure.
bus::Calibration calibration_message(const SubjectFusion& fusion, const MessageOrigin& origin, std::int64_t stamp_ns);
// --- calibration shared by redundant fusions and restarts (docs/failover.md) ------------------

/// Who computed a calibration (source id) and when (stamp_ns, the computing fusion's wall
/// clock): the order in which calibrations replace each other. A fusion that adopts a peer's
/// calibration re-announces it with this origin unchanged, so nobody takes it for a new one.
struct CalibrationOrigin {
  std::uint32_t source_id = 0;
  std::int64_t stamp_ns = 0;
  friend bool operator==(const CalibrationOrigin&, const CalibrationOrigin&) = default;
  /// Later stamp first, then higher source id: a strict total order of calibrations.
  friend std::strong_ordering operator<=>(const CalibrationOrigin& a, const CalibrationOrigin& b) {
    if (auto c = a.stamp_ns <=> b.stamp_ns; c != 0) return c;
    return a.source_id <=> b.source_id;
  }
};
inline CalibrationOrigin origin_of(const bus::Calibration& c) { return {c.source_id, c.stamp_ns}; }

/// The rule of a redundant pair and of restarts: a fusion adopts a Calibration read from the
/// topic (or its state file) for a subject when it carries a calibration (pose ≠ None, a
/// calibrated segment) and its origin is newer than `in_force` — the origin of the calibration
/// in force here, or of our last reset (nullopt: none ever). Newer = later stamp, then higher
/// source id: a strict order, so every adoption moves forward and all fusions end on the newest
/// calibration; our own, echoed back or re-announced by a peer, is not newer than itself (no
/// ping-pong), yet a restarted fusion takes its own earlier one back from a peer. Wall clocks
/// of the fusion hosts must agree (docs/failover.md).
bool should_adopt(const bus::Calibration& peer, std::optional<CalibrationOrigin> in_force);

/// The message's calibration in core's terms (its calibrated segments), nullopt when it
/// carries none. Quaternions are not checked here: SubjectFusion::restore_calibration does.
std::optional<Calibration> calibration_from_message(const bus::Calibration& c);
/// None → nullopt; AutoStill → Auto.
std::optional<CalibrationStart> start_from_message(bus::CalibrationPose p);

/// A Calibration message ⇄ the state file's record (io/calibration_state.hpp).
io::CalibrationState to_state(const bus::Calibration& c);
/// Segments of `map` without a calibration in the file are Pending, unmapped ones NoSensor;
/// calibrated ones Calibrated (as calibration_message() says of a restored calibration).
bus::Calibration from_state(const io::CalibrationState& s, const SensorMap& map);

/// The subject's health: state, frame counts, per-sensor counters and flags.
bus::Status status_message(const SubjectFusion& fusion, const MessageOrigin& origin, std::int64_t stamp_ns,
                           std::uint64_t frames_published);

}  // namespace twistmocap::nodes
