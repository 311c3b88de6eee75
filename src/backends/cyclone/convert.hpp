#pragma once
// Private to the Cyclone backend: bus values <-> idlc C structs, field by field.
// Generated types are only forward-declared here; convert.cpp includes them.

#include "twistmocap/bus/messages.hpp"

struct twistmocap_msg_ImuSample;
struct twistmocap_msg_ImuHubSample;
struct twistmocap_msg_Skeleton;
struct twistmocap_msg_Calibration;
struct twistmocap_msg_Command;
struct twistmocap_msg_Status;

namespace twistmocap::backends::cyclone {

struct WriteScratch;  // convert_ros2.hpp

void to_wire(const bus::ImuSample& in, twistmocap_msg_ImuSample& out);
/// out.samples points into scratch.hub_samples (as the ROS types do: valid while both live).
/// The caller (common::Writer) has refused more than bus::kMaxHubSamples elements.
void to_wire(const bus::ImuHubSample& in, twistmocap_msg_ImuHubSample& out, WriteScratch& scratch);
void to_wire(const bus::Skeleton& in, twistmocap_msg_Skeleton& out);
void to_wire(const bus::Calibration& in, twistmocap_msg_Calibration& out);
void to_wire(const bus::Command& in, twistmocap_msg_Command& out);
void to_wire(const bus::Status& in, twistmocap_msg_Status& out);

void from_wire(const twistmocap_msg_ImuSample& in, bus::ImuSample& out);
/// Takes every element the wire carried; the fusion checks the bound.
void from_wire(const twistmocap_msg_ImuHubSample& in, bus::ImuHubSample& out);
void from_wire(const twistmocap_msg_Skeleton& in, bus::Skeleton& out);
void from_wire(const twistmocap_msg_Calibration& in, bus::Calibration& out);
void from_wire(const twistmocap_msg_Command& in, bus::Command& out);
void from_wire(const twistmocap_msg_Status& in, bus::Status& out);

}  // namespace twistmocap::backends::cyclone
