#pragma once
// Private to the backends: which fields of a bus value form its DDS key, in one place.
// subject_id on every topic, and sensor_id on the imu topic.

#include <type_traits>

#include "twistmocap/bus/endpoint.hpp"
#include "twistmocap/bus/messages.hpp"

namespace twistmocap::backends::common {

template <class Bus>
inline constexpr bool kHasSensorKey = std::is_same_v<Bus, bus::ImuSample>;

template <class Bus>
bus::InstanceKey key_of(const Bus& sample) {
  bus::InstanceKey k{sample.subject_id, 0};
  if constexpr (kHasSensorKey<Bus>) k.sensor_id = sample.sensor_id;
  return k;
}

/// A value that carries only `key` (what dispose / unregister hand to the middleware).
template <class Bus>
Bus keyed(const bus::InstanceKey& key) {
  Bus b{};
  b.subject_id = key.subject_id;
  if constexpr (kHasSensorKey<Bus>) b.sensor_id = key.sensor_id;
  return b;
}

}  // namespace twistmocap::backends::common
