// Range-of-motion summary as CSV and JSON (range_of_motion_table.hpp). The JSON is written by hand:
// flat, names without characters to escape, and io links no JSON library.
#include "twistmocap/io/range_of_motion_table.hpp"

#include <cmath>

#include "twistmocap/io/csv.hpp"

namespace twistmocap::io {

namespace {

std::string_view side_name(JointId j) {
  switch (side(child(j))) {
    case Side::Left: return "left";
    case Side::Right: return "right";
    case Side::None: break;
  }
  return "midline";
}

void json_number(std::string& out, double v) {
  if (std::isfinite(v)) append_number(out, v + 0.0);  // "0", not "-0"
  else out += "null";
}

void json_string(std::string& out, std::string_view key, std::string_view v) {
  out.append("\"").append(key).append("\": \"").append(v).append("\"");
}

}  // namespace

std::string format_range_of_motion_csv(const RangeOfMotion& rom) {
  std::string out = "joint,side,angle,plane,frames,min_deg,max_deg,range_deg,asymmetry_pct\n";
  for (const auto& a : rom.angles) {
    out.append(name(a.joint)).append(",").append(side_name(a.joint)).append(",").append(a.angle).append(",");
    out.append(to_string(a.plane)).append(",");
    append_integer(out, static_cast<std::int64_t>(a.frames));
    for (double v : {a.min_deg, a.max_deg, a.range_deg, a.asymmetry_pct}) (out += ',', append_number(out, v + 0.0));
    out += '\n';
  }
  return out;
}

std::string format_range_of_motion_json(const RangeOfMotion& rom) {
  std::string out = "{\n  \"frames\": ";
  append_integer(out, static_cast<std::int64_t>(rom.frames));
  out += ",\n  \"trial_frames\": ";
  append_integer(out, static_cast<std::int64_t>(rom.trial_frames));
  out += ",\n  ";
  json_string(out, "asymmetry", "|range_left - range_right| / max(range_left, range_right) * 100 %");
  out += ",\n  \"angles\": [";
  bool first = true;
  for (const auto& a : rom.angles) {
    out += first ? "\n    {" : ",\n    {";
    first = false;
    json_string(out, "joint", name(a.joint));
    out += ", ";
    json_string(out, "side", side_name(a.joint));
    out += ", ";
    json_string(out, "angle", a.angle);
    out += ", \"plane\": ";
    if (a.plane == AnglePlane::None) out += "null";
    else out.append("\"").append(to_string(a.plane)).append("\"");
    out += ", \"frames\": ";
    append_integer(out, static_cast<std::int64_t>(a.frames));
    const std::pair<const char*, double> values[] = {
        {"min_deg", a.min_deg}, {"max_deg", a.max_deg}, {"range_deg", a.range_deg}, {"asymmetry_pct", a.asymmetry_pct}};
    for (const auto& [k, v] : values) {
      out.append(", \"").append(k).append("\": ");
      json_number(out, v);
    }
    out += "}";
  }
  out += "\n  ]\n}\n";
  return out;
}

}  // namespace twistmocap::io
