#pragma once
// The command-line names of the enums the commands take (enum_option.hpp), in --help order.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "enum_option.hpp"
#include "twistmocap/bus/options.hpp"
#include "twistmocap/core/filters/filter_kind.hpp"
#include "twistmocap/core/sim/noise_model.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"
#include "twistmocap/nodes/imu_node.hpp"

namespace twistmocap::cli {

/// bus::parse_vendor's names, aliases included (the bus's own name() is the listed one).
inline constexpr std::array<EnumName<bus::Vendor>, 5> kVendorNames{{
    {"fastdds", bus::Vendor::FastDds},
    {"cyclone", bus::Vendor::Cyclone},
    {"fast-dds", bus::Vendor::FastDds, false},
    {"fastrtps", bus::Vendor::FastDds, false},
    {"cyclonedds", bus::Vendor::Cyclone, false},
}};

inline constexpr std::array<EnumName<bus::Discovery>, 4> kDiscoveryNames{{
    {"localhost", bus::Discovery::Localhost},
    {"subnet", bus::Discovery::Subnet},
    {"peers", bus::Discovery::Peers},
    {"server", bus::Discovery::Server},
}};

inline constexpr std::array<EnumName<nodes::ImuSource>, 2> kImuSourceNames{{
    {"raw", nodes::ImuSource::Raw},
    {"quaternion", nodes::ImuSource::Quaternion},
}};

inline constexpr std::array<EnumName<Placement>, 2> kPlacementNames{{
    {"tidy", Placement::Tidy},
    {"random", Placement::Random},
}};

/// kFilterKindNames, and "complementary" for the Tian filter (the IMU node's older name for it).
inline constexpr auto kFilterNames = [] {
  std::array<EnumName<FilterKind>, kFilterKindNames.size() + 1> names{};
  for (std::size_t i = 0; i < kFilterKindNames.size(); ++i)
    names[i] = {kFilterKindNames[i].first, kFilterKindNames[i].second};
  names.back() = {"complementary", FilterKind::Tian, false};
  return names;
}();

/// The first (listed) name of `value` in `table`.
template <class Table, class E>
constexpr std::string_view name_in(const Table& table, E value) {
  for (const auto& e : table)
    if (e.value == value) return e.name;
  return "?";
}

/// The noise profiles (core/sim/noise_model.hpp), for IsMember.
inline std::vector<std::string> noise_names() {
  const auto names = noise_profile_names();
  return {names.begin(), names.end()};
}

/// The built-in motions, "a, b, c", for help texts and messages.
inline std::string motion_names() {
  std::string s;
  for (auto n : builtin_motion_names()) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

}  // namespace twistmocap::cli
