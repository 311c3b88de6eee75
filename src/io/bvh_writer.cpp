// BVH export (bvh_writer.hpp).
#include "twistmocap/io/bvh_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "twistmocap/core/lie/units.hpp"
#include "twistmocap/io/csv.hpp"

namespace twistmocap::io {

Eigen::Matrix3d bvh_R_world() {
  Eigen::Matrix3d B;  // rows: BVH X, Y, Z in our axes
  B << 0.0, 1.0, 0.0,  //
      0.0, 0.0, 1.0,   //
      1.0, 0.0, 0.0;
  return B;
}

namespace {

/// R = Rz(a) · Ry(b) · Rx(c) [deg]. At |cos b| below 1e-12 (b = ±90°), c := 0 and a takes the turn.
std::array<double, 3> zyx_deg(const Eigen::Matrix3d& R) {
  const double cb = std::hypot(R(2, 1), R(2, 2));
  const double b = std::atan2(-R(2, 0), cb);
  double a = 0.0, c = 0.0;
  if (cb < 1e-12) {
    a = std::atan2(-R(0, 1), R(1, 1));
  } else {
    a = std::atan2(R(1, 0), R(0, 0));
    c = std::atan2(R(2, 1), R(2, 2));
  }
  return {a * kDegPerRad, b * kDegPerRad, c * kDegPerRad};
}

class HierarchyWriter {
 public:
  HierarchyWriter(const BodyModel& model, double scale, std::string& out) : model_(model), scale_(scale), out_(out) {}

  void segment(SegmentId s, int depth) {
    const std::string pad(static_cast<std::size_t>(depth) * 2, ' ');
    out_ += pad;
    out_ += s == SegmentId::Pelvis ? "ROOT " : "JOINT ";
    out_.append(name(s)).append("\n").append(pad).append("{\n");
    // Offset from the parent segment's origin (its proximal joint centre; the pelvis: the root).
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    if (const auto j = proximal_joint(s)) offset = model_.joint(*j).centre - origin(parent(*j));
    line(pad + "  OFFSET", offset);
    out_ += pad;
    out_ += s == SegmentId::Pelvis ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
                                   : "  CHANNELS 3 Zrotation Yrotation Xrotation\n";
    bool leaf = true;
    for (std::size_t j = 0; j < kJointCount; ++j)
      if (kJointParent[j] == s) {
        segment(child(static_cast<JointId>(j)), depth + 1);
        leaf = false;
      }
    if (leaf) {
      out_.append(pad).append("  End Site\n").append(pad).append("  {\n");
      line(pad + "    OFFSET", model_.segment(s).tip);
      out_.append(pad).append("  }\n");
    }
    out_.append(pad).append("}\n");
  }

 private:
  Eigen::Vector3d origin(SegmentId s) const {
    const auto j = proximal_joint(s);
    return j ? model_.joint(*j).centre : Eigen::Vector3d::Zero();
  }
  void line(const std::string& head, const Eigen::Vector3d& v_world) {
    const Eigen::Vector3d v = bvh_R_world() * v_world * scale_;
    out_ += head;
    for (int i = 0; i < 3; ++i) (out_ += ' ', append_number(out_, v[i]));
    out_ += '\n';
  }
  const BodyModel& model_;
  double scale_;
  std::string& out_;
};

// Segments in the order the hierarchy lists them (depth first from the pelvis, joint order).
void file_order(SegmentId s, std::vector<SegmentId>& order) {
  order.push_back(s);
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (kJointParent[j] == s) file_order(child(static_cast<JointId>(j)), order);
}

}  // namespace

std::string format_bvh(const BodyModel& model, std::span<const SkeletonFrame> frames, const BvhExportParams& params) {
  std::string out = "HIERARCHY\n";
  HierarchyWriter(model, params.units_per_metre, out).segment(SegmentId::Pelvis, 0);
  double frame_time = params.default_frame_time_s;
  if (frames.size() >= 2) {
    std::vector<std::int64_t> dt;
    for (std::size_t i = 1; i < frames.size(); ++i) dt.push_back(frames[i].stamp_ns - frames[i - 1].stamp_ns);
    std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
    if (dt[dt.size() / 2] > 0) frame_time = static_cast<double>(dt[dt.size() / 2]) * 1e-9;
  }
  out += "MOTION\nFrames: " + std::to_string(frames.size()) + "\nFrame Time: ";
  append_number(out, frame_time);
  out += '\n';
  std::vector<SegmentId> order;
  file_order(SegmentId::Pelvis, order);
  const Eigen::Matrix3d B = bvh_R_world();
  for (const SkeletonFrame& f : frames) {
    bool first = true;
    const auto value = [&out, &first](double v) {
      if (!first) out += ' ';
      first = false;
      append_number(out, v);
    };
    const SE3& root = f.segments[index(SegmentId::Pelvis)].world_T_segment;
    const Eigen::Vector3d p = B * root.translation() * params.units_per_metre;
    for (int i = 0; i < 3; ++i) value(p[i]);
    for (const SegmentId s : order) {
      const auto j = proximal_joint(s);
      const Eigen::Matrix3d R = j ? f.parent_R_child[index(*j)].normalized().toRotationMatrix() : root.rotation();
      for (double a : zyx_deg(B * R * B.transpose())) value(a);
    }
    out += '\n';
  }
  return out;
}

BvhMapping twistmocap_bvh_mapping(const BvhExportParams& params) {
  BvhMapping m;
  m.name = "twistmocap";
  m.length_scale_m = 1.0 / params.units_per_metre;
  m.world_R_bvh = bvh_R_world().transpose();
  m.root_position_joints = {std::string(name(SegmentId::Pelvis))};
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    m.segments[s] = BvhSegmentSource{std::string(kSegmentNames[s]), {}, {}, 0.0};
  return m;
}

}  // namespace twistmocap::io
