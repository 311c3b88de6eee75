// Vendor map YAML (vendor_map_yaml.hpp) and matching vendor sensors to segments.

#include "twistmocap/io/vendor_map_yaml.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <utility>

#include "yaml_support.hpp"

namespace twistmocap::io {

namespace {
using namespace yaml_support;
constexpr std::array<std::string_view, 2> kTopKeys = {"version", "sensors"};
constexpr std::uint32_t kFormatVersion = 1;

struct BodyName {
  std::string_view body;
  SegmentId segment;
};
// OpenSim bodies (Rajagopal 2015, gait2392) → our segments; several bodies share a segment
// (radius/ulna: forearm; talus/calcn/toes: foot).
constexpr std::array<BodyName, 25> kBodies{{
    {"pelvis", SegmentId::Pelvis},          {"torso", SegmentId::Torso},
    {"head", SegmentId::Head},              {"humerus_r", SegmentId::RightUpperArm},
    {"radius_r", SegmentId::RightForearm},  {"ulna_r", SegmentId::RightForearm},
    {"hand_r", SegmentId::RightHand},       {"humerus_l", SegmentId::LeftUpperArm},
    {"radius_l", SegmentId::LeftForearm},   {"ulna_l", SegmentId::LeftForearm},
    {"hand_l", SegmentId::LeftHand},        {"femur_r", SegmentId::RightThigh},
    {"tibia_r", SegmentId::RightShank},     {"talus_r", SegmentId::RightFoot},
    {"calcn_r", SegmentId::RightFoot},      {"toes_r", SegmentId::RightFoot},
    {"femur_l", SegmentId::LeftThigh},      {"tibia_l", SegmentId::LeftShank},
    {"talus_l", SegmentId::LeftFoot},       {"calcn_l", SegmentId::LeftFoot},
    {"toes_l", SegmentId::LeftFoot},        {"sternum", SegmentId::Torso},
    {"thorax", SegmentId::Torso},           {"skull", SegmentId::Head},
    {"lumbar", SegmentId::Pelvis},
}};

std::string lower(std::string_view s) {
  std::string o(s);
  for (auto& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return o;
}

std::vector<std::string> all_names() {
  std::vector<std::string> n;
  for (auto s : kSegmentNames) n.emplace_back(s);
  for (const auto& b : kBodies) n.emplace_back(b.body);
  return n;
}

// The names a sensor answers to (lower case): its label, the file name, the stem, and every
// '_'-separated prefix of the stem ("Pelvis_20210820_202113_836" → "pelvis", "pelvis_20210820", …).
std::vector<std::string> names_of(const VendorSensor& s) {
  std::vector<std::string> n{lower(s.name)};
  if (!s.file.empty()) {
    const std::filesystem::path p(s.file);
    n.push_back(lower(p.filename().string()));
    const std::string stem = lower(p.stem().string());
    n.push_back(stem);
    for (std::size_t k = stem.find('_'); k != std::string::npos; k = stem.find('_', k + 1)) n.push_back(stem.substr(0, k));
  }
  return n;
}

std::string label(const VendorSensor& s) {
  const std::string file = std::filesystem::path(s.file).filename().string();
  return file.empty() || s.name == std::filesystem::path(s.file).stem().string() ? s.name : s.name + " (" + file + ")";
}
}  // namespace

std::optional<SegmentId> segment_from_body_name(std::string_view name) {
  std::string n = lower(name);
  if (n.ends_with("_imu")) n.resize(n.size() - 4);
  if (const auto s = segment_from_name(n)) return s;
  for (const auto& b : kBodies)
    if (b.body == n) return b.segment;
  return std::nullopt;
}

VendorMap parse_vendor_map(const std::string& yaml_text, const std::string& src) {
  const YAML::Node root = load(yaml_text, src);
  if (!root.IsDefined() || root.IsNull())
    throw InputError(src, "the file is empty; expected 'sensors:' with lines '<file, sensor or column>: <segment>'");
  expect_map(src, root, "the vendor-map file");
  check_keys(src, root, kTopKeys, "the vendor-map file");
  if (const Entry v = lookup(root, "version")) {
    if (uint32(src, v.value, "version", &v.key) != kFormatVersion)
      fail(src, v.value, "unsupported version " + v.value.Scalar() + " (this program reads version " +
                             std::to_string(kFormatVersion) + ")");
  }
  const Entry e = lookup(root, "sensors");
  if (!e) throw InputError(where(src, root), "missing required key 'sensors' (lines '<file, sensor or column>: <segment>')");
  if (e.value.IsNull()) fail(src, e.key, "'sensors' is empty: map at least one sensor to a segment");
  expect_map(src, e.value, "sensors");
  VendorMap map;
  map.source = src;
  std::array<int, kSegmentCount> seg_line{};
  for (auto it = e.value.begin(); it != e.value.end(); ++it) {
    const std::string key = text(src, it->first, "a sensor name");
    const int line = it->first.Mark().line + 1;
    for (const auto& prev : map.entries)
      if (lower(prev.key) == lower(key))
        fail(src, it->first, "duplicate sensor '" + key + "' (first given on line " + std::to_string(prev.line) + ")");
    const std::string s = text(src, it->second, "the segment of '" + key + "'", &it->first);
    const auto seg = segment_from_body_name(s);
    if (!seg)
      fail(src, it->second, "unknown segment '" + s + "' for '" + key + "'" + suggestion(s, all_names()) +
                                "; segments: " + join(kSegmentNames) + " (or OpenSim bodies: femur_r, tibia_l, …)");
    if (const int prev = seg_line[index(*seg)])
      fail(src, it->second, "segment " + std::string(name(*seg)) + " already has a sensor (line " +
                                std::to_string(prev) + "); a segment carries at most one sensor");
    seg_line[index(*seg)] = line;
    map.entries.push_back({key, *seg, line});
  }
  return map;
}

VendorMap load_vendor_map(const std::string& path) { return parse_vendor_map(read_file(path), path); }

VendorStreams map_vendor_sensors(const std::vector<VendorRecording>& recordings, const VendorMap* map) {
  VendorStreams out;
  std::array<std::string, kSegmentCount> taken{};
  std::vector<std::string> key_used(map ? map->entries.size() : 0);
  SensorId next = 1;
  for (const auto& rec : recordings)
    for (const auto& s : rec.sensors) {
      const auto names = names_of(s);
      std::optional<SegmentId> seg;
      std::string how;
      if (map)
        for (std::size_t k = 0; k < map->entries.size() && !seg; ++k) {
          const auto& en = map->entries[k];
          if (std::find(names.begin(), names.end(), lower(en.key)) == names.end()) continue;
          if (!key_used[k].empty())
            throw InputError(map->source + ":" + std::to_string(en.line),
                             "'" + en.key + "' matches two sensors: " + key_used[k] + " and " + label(s));
          key_used[k] = label(s);
          seg = en.segment;
          how = map->source + ":" + std::to_string(en.line);
        }
      if (!seg)
        if ((seg = segment_from_body_name(s.name))) how = "built-in name";
      if (!seg) {
        out.unmapped.push_back(label(s));
        continue;
      }
      if (!taken[index(*seg)].empty())
        throw InputError(how == "built-in name" ? s.file : how, "segment " + std::string(name(*seg)) +
                                                                    " given two sensors: " + taken[index(*seg)] +
                                                                    " and " + label(s));
      taken[index(*seg)] = label(s);
      const SensorId id = next++;
      out.map.assign(id, *seg);
      if (s.orientation) {
        QuaternionStream q = *s.orientation;
        q.sensor = id;
        out.orientation.push_back(std::move(q));
      }
      if (s.raw) {
        RawStream r = *s.raw;
        r.sensor = id;
        out.raw.push_back(std::move(r));
      }
      out.assignments.push_back("sensor " + std::to_string(id) + " = " + label(s) + " -> " + std::string(name(*seg)) +
                                " (" + how + ")");
    }
  // One time base for all: t = 0 at the earliest mapped sample (the files of one recording share
  // their device clock, so this keeps them aligned).
  std::optional<std::int64_t> t0;
  for (const auto& q : out.orientation)
    if (!q.t_ns.empty()) t0 = std::min(t0.value_or(q.t_ns.front()), q.t_ns.front());
  for (const auto& r : out.raw)
    if (!r.t_ns.empty()) t0 = std::min(t0.value_or(r.t_ns.front()), r.t_ns.front());
  out.t0_ns = t0.value_or(0);
  for (auto& q : out.orientation)
    for (auto& t : q.t_ns) t -= out.t0_ns;
  for (auto& r : out.raw)
    for (auto& t : r.t_ns) t -= out.t0_ns;
  return out;
}

}  // namespace twistmocap::io
