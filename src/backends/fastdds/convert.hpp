#pragma once
// Private to the Fast DDS backend: bus values <-> fastddsgen types, field by field.
// Generated types are only forward-declared here; convert.cpp includes them.

#include "twistmocap/bus/messages.hpp"

namespace twistmocap::msg {
class ImuSample;
class ImuHubSample;
class Skeleton;
class Calibration;
class Command;
class Status;
}  // namespace twistmocap::msg

namespace twistmocap::backends::fastdds {

void to_wire(const bus::ImuSample& in, msg::ImuSample& out);
void to_wire(const bus::ImuHubSample& in, msg::ImuHubSample& out);
void to_wire(const bus::Skeleton& in, msg::Skeleton& out);
void to_wire(const bus::Calibration& in, msg::Calibration& out);
void to_wire(const bus::Command& in, msg::Command& out);
void to_wire(const bus::Status& in, msg::Status& out);

void from_wire(const msg::ImuSample& in, bus::ImuSample& out);
/// Takes every element the wire carried; the fusion checks the bound (fastddsgen 2.3's
/// deserializer does not).
void from_wire(const msg::ImuHubSample& in, bus::ImuHubSample& out);
void from_wire(const msg::Skeleton& in, bus::Skeleton& out);
void from_wire(const msg::Calibration& in, bus::Calibration& out);
void from_wire(const msg::Command& in, bus::Command& out);
void from_wire(const msg::Status& in, bus::Status& out);

}  // namespace twistmocap::backends::fastdds
