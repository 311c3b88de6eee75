#pragma once
// Core fusion values ⇄ bus messages: pure functions, one place for every mapping between the
// core enums and their wire counterparts (FusionState, CalibrationStart ↔ CalibrationPose,
// SegmentCalibrationStatus, commands). The fusion node calls these and nothing else converts.

#include <cstdint>
#include <optional>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/core/fusion/subject_fusion.hpp"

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
/// The subject's health: state, frame counts, per-sensor counters and flags.
bus::Status status_message(const SubjectFusion& fusion, const MessageOrigin& origin, std::int64_t stamp_ns,
                           std::uint64_t frames_published);

}  // namespace twistmocap::nodes
