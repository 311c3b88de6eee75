#pragma once
// Private to the backends: which fields of a bus value form its DDS key, in one place.
// subject_id on each of our topics, and sensor_id on the imu topic (hub_id on the imu_hub
// topic, carried in InstanceKey::sensor_id); none on the ROS 2 topics.

#include <type_traits>

#include "twistmocap/bus/endpoint.hpp"
#include "twistmocap/bus/messages.hpp"

namespace twistmocap::backends::common {

/// Our types are keyed by subject_id; the ROS 2 types have no key (one instance per topic).
template <class Bus>
inline constexpr bool kHasKey = requires(const Bus& b) { b.subject_id; };

/// The key has a second uint32 (8 key bytes): ImuSample's sensor_id, ImuHubSample's hub_id;
/// InstanceKey::sensor_id holds it.
template <class Bus>
inline constexpr bool kHasSensorKey = std::is_same_v<Bus, bus::ImuSample> || std::is_same_v<Bus, bus::ImuHubSample>;

/// {0, 0} for the keyless ROS types.
template <class Bus>
bus::InstanceKey key_of(const Bus& sample) {
  bus::InstanceKey k;
  if constexpr (kHasKey<Bus>) k.subject_id = sample.subject_id;
  if constexpr (std::is_same_v<Bus, bus::ImuHubSample>) k.sensor_id = sample.hub_id;
  else if constexpr (kHasSensorKey<Bus>) k.sensor_id = sample.sensor_id;
  return k;
}

/// A value that carries only `key` (what dispose / unregister hand to the middleware).
template <class Bus>
Bus keyed(const bus::InstanceKey& key) {
  Bus b{};
  if constexpr (kHasKey<Bus>) b.subject_id = key.subject_id;
  if constexpr (std::is_same_v<Bus, bus::ImuHubSample>) b.hub_id = key.sensor_id;
  else if constexpr (kHasSensorKey<Bus>) b.sensor_id = key.sensor_id;
  return b;
}

}  // namespace twistmocap::backends::common
