// OpenSim .mot writer (opensim_mot.hpp).
#include "twistmocap/io/opensim_mot.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "twistmocap/io/csv.hpp"

namespace twistmocap::io {

namespace {

void append_time(std::string& out, std::int64_t stamp_ns) { append_number(out, static_cast<double>(stamp_ns) * 1e-9); }

// OpenSim reads "NaN" (std::stod); our own "nan" would do as well, this is its spelling.
void append_value(std::string& out, double v, bool valid) {
  if (valid) append_number(out, v + 0.0);  // + 0.0: "0", not "-0"
  else out += "NaN";
}

}  // namespace

std::string format_opensim_mot(std::span<const SkeletonFrame> frames, const RajagopalParams& params) {
  const auto& coords = rajagopal_coordinates();
  std::vector<RajagopalPose> poses;
  poses.reserve(frames.size());
  std::array<bool, kRajagopalCoordinateCount> used{};
  for (const auto& f : frames) {
    poses.push_back(rajagopal_pose(f, params));
    for (std::size_t c = 0; c < coords.size(); ++c) used[c] = used[c] || poses.back().validity[c] == Validity::Measured;
  }
  const auto columns = static_cast<std::size_t>(std::count(used.begin(), used.end(), true));
  std::string out = "Coordinates\nversion=1\nnRows=" + std::to_string(frames.size()) +
                    "\nnColumns=" + std::to_string(columns + 1) +
                    "\ninDegrees=yes\n"
                    "\nUnits are S.I. units (second, meters, Newtons, ...)\n"
                    "Angles in degrees; coordinates of Rajagopal et al. 2015, written by twistmocap.\n"
                    "\nendheader\ntime";
  for (std::size_t c = 0; c < coords.size(); ++c)
    if (used[c]) (out += '\t').append(coords[c].name);
  out += '\n';
  for (std::size_t i = 0; i < frames.size(); ++i) {
    append_time(out, frames[i].stamp_ns);
    for (std::size_t c = 0; c < coords.size(); ++c) {
      if (!used[c]) continue;
      out += '\t';
      append_value(out, poses[i].value[c], poses[i].validity[c] == Validity::Measured);
    }
    out += '\n';
  }
  return out;
}

}  // namespace twistmocap::io
