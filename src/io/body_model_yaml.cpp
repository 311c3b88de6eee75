// Body-model YAML reader (format: docs/body-model.md, config/body/default.yaml).

#include "twistmocap/io/body_model_yaml.hpp"

#include <array>
#include <map>
#include <stdexcept>
#include <string_view>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "yaml_support.hpp"

namespace twistmocap::io {

namespace {

using namespace yaml_support;

constexpr std::array<std::string_view, 8> kTopKeys = {"version",          "subject",     "height_m",
                                                      "segment_lengths_m", "shoulder_width_m",
                                                      "hip_width_m",       "tree",        "joint_centres_m"};
constexpr std::uint32_t kFormatVersion = 1;
/// Plausible body heights [m]: outside, the value is most likely in the wrong unit (cm, mm).
constexpr double kMinHeight = 0.3, kMaxHeight = 3.0;

SegmentId segment_name(const std::string& src, const YAML::Node& n, const std::string& what) {
  const std::string s = text(src, n, what);
  if (const auto id = segment_from_name(s)) return *id;
  fail(src, n, "unknown segment '" + s + "'" + suggestion(s, kSegmentNames) + "; segments: " + join(kSegmentNames));
}

JointId joint_name(const std::string& src, const YAML::Node& n, const std::string& what) {
  const std::string s = text(src, n, what);
  if (const auto id = joint_from_name(s)) return *id;
  fail(src, n, "unknown joint '" + s + "'" + suggestion(s, kJointNames) + "; joints: " + join(kJointNames));
}

std::string m_str(double v) {
  std::ostringstream ss;
  ss << v << " m";
  return ss.str();
}

/// For each segment, the joint its tip reaches in the built model (torso → neck, thigh → knee,
/// pelvis → waist, …), or none for a free tip (head vertex, finger tip, toe).
std::array<std::optional<JointId>, kSegmentCount> distal_joints(const BodyModel& m) {
  std::array<std::optional<JointId>, kSegmentCount> out{};
  for (std::size_t si = 0; si < kSegmentCount; ++si) {
    const auto s = static_cast<SegmentId>(si);
    const auto prox = proximal_joint(s);
    const Eigen::Vector3d origin = prox ? m.joint(*prox).centre : Eigen::Vector3d::Zero();
    const Eigen::Vector3d end = origin + m.segment(s).tip;
    for (std::size_t ji = 0; ji < kJointCount; ++ji) {
      const auto j = static_cast<JointId>(ji);
      if (m.joint(j).parent == s && (m.joint(j).centre - end).norm() < 1e-9) {
        out[si] = j;
        break;
      }
    }
  }
  return out;
}

void apply_tree(const std::string& src, const Entry& e, BodyModel& model) {
  const YAML::Node tree = e.value;
  expect_map(src, tree, "tree", &e.key);
  check_unique_keys(src, tree, "tree");
  std::array<SegmentId, kJointCount> parents{};
  for (std::size_t j = 0; j < kJointCount; ++j) parents[j] = model.joints[j].parent;
  std::map<JointId, YAML::Mark> line;
  for (auto it = tree.begin(); it != tree.end(); ++it) {
    const JointId j = joint_name(src, it->first, "a joint in tree");
    if (it->second.IsNull()) fail(src, it->first, "joint " + std::string(name(j)) + " needs a parent segment");
    const SegmentId p = segment_name(src, it->second, "the parent of " + std::string(name(j)));
    if (p == child(j))
      fail(src, it->second, "joint " + std::string(name(j)) + " cannot have its own segment " +
                                std::string(name(p)) + " as parent");
    parents[index(j)] = p;
    line[j] = it->second.Mark();
  }
  // Cycle check with the chain spelled out: joint → parent segment → the joint moving it → …
  for (std::size_t start = 0; start < kJointCount; ++start) {
    std::array<bool, kJointCount> seen{};
    std::vector<JointId> path;
    JointId cur = static_cast<JointId>(start);
    while (true) {
      if (seen[index(cur)]) {
        // Report at the file line of the first listed joint on the cycle.
        std::string chain;
        const auto first = std::find(path.begin(), path.end(), cur);
        std::optional<YAML::Mark> mark;
        for (auto k = first; k != path.end(); ++k) {
          chain += std::string(name(*k)) + " → " + std::string(name(parents[index(*k)])) + " → ";
          if (!mark && line.count(*k)) mark = line[*k];
        }
        chain += std::string(name(cur));
        throw InputError(mark ? where(src, *mark) : where(src, e.key),
                         "the tree has a cycle: " + chain +
                             " (joint → parent segment → the joint that moves it); every chain must end at pelvis");
      }
      seen[index(cur)] = true;
      path.push_back(cur);
      const SegmentId p = parents[index(cur)];
      if (p == SegmentId::Pelvis) break;
      cur = *proximal_joint(p);
    }
  }
  for (std::size_t j = 0; j < kJointCount; ++j) model.joints[j].parent = parents[j];
  if (const auto why = compute_order(parents, model.order)) fail(src, e.key, "tree: " + *why);
}

void apply_joint_centres(const std::string& src, const Entry& e,
                         const std::array<std::optional<JointId>, kSegmentCount>& distal, BodyModel& model) {
  const YAML::Node centres = e.value;
  expect_map(src, centres, "joint_centres_m", &e.key);
  check_unique_keys(src, centres, "joint_centres_m");
  for (auto it = centres.begin(); it != centres.end(); ++it) {
    const JointId j = joint_name(src, it->first, "a joint in joint_centres_m");
    const YAML::Node v = it->second;
    const std::string what = "the centre of " + std::string(name(j));
    if (!v.IsSequence() || v.size() != 3)
      fail(src, v.IsNull() ? it->first : v, what + " must be a list of three numbers [x, y, z] in metres, got " + describe(v));
    Eigen::Vector3d c;
    for (int k = 0; k < 3; ++k) c[k] = number(src, v[k], what + " (" + "xyz"[k] + ")");
    model.joints[index(j)].centre = c;
  }
  // Keep each segment ending at the joint its tip reached: tip = distal centre − proximal centre.
  for (std::size_t si = 0; si < kSegmentCount; ++si) {
    const auto s = static_cast<SegmentId>(si);
    if (!distal[si]) continue;
    const auto prox = proximal_joint(s);
    const Eigen::Vector3d origin = prox ? model.joint(*prox).centre : Eigen::Vector3d::Zero();
    auto& seg = model.segments[si];
    seg.tip = model.joint(*distal[si]).centre - origin;
    seg.length_m = seg.tip.norm();
    if (!(seg.length_m > 1e-6))
      fail(src, e.key, "joint_centres_m: segment " + std::string(name(s)) + " gets zero length (" +
                             (prox ? std::string(name(*prox)) : std::string("the root")) + " and " +
                             std::string(name(*distal[si])) + " coincide)");
  }
}

}  // namespace

BodyModel parse_body_model(const std::string& yaml_text, const std::string& src) {
  const YAML::Node root = load(yaml_text, src);
  if (!root.IsDefined() || root.IsNull())
    throw InputError(src, "the file is empty; expected a mapping with at least 'height_m: <metres>'");
  expect_map(src, root, "the body-model file");
  check_keys(src, root, kTopKeys, "the body-model file");

  if (const Entry v = lookup(root, "version")) {
    if (uint32(src, v.value, "version", &v.key) != kFormatVersion)
      fail(src, v.value, "unsupported version " + v.value.Scalar() + " (this program reads version " +
                             std::to_string(kFormatVersion) + ")");
  }
  std::string subject;
  if (const Entry v = lookup(root, "subject")) subject = text(src, v.value, "subject", &v.key);

  const Entry h = lookup(root, "height_m");
  if (!h) throw InputError(where(src, root), "missing required key 'height_m' (body height in metres)");
  const double height = positive(src, h.value, "height_m", &h.key);
  if (height < kMinHeight || height > kMaxHeight)
    fail(src, h.value, "height_m must be in metres (between 0.3 and 3), got " + h.value.Scalar());

  SegmentLengths measured;
  if (const Entry e = lookup(root, "segment_lengths_m")) {
    const YAML::Node lengths = e.value;
    expect_map(src, lengths, "segment_lengths_m", &e.key);
    check_unique_keys(src, lengths, "segment_lengths_m");
    for (auto it = lengths.begin(); it != lengths.end(); ++it) {
      const SegmentId s = segment_name(src, it->first, "a segment in segment_lengths_m");
      const std::string what = "the length of " + std::string(name(s));
      const double v = positive(src, it->second, what, &it->first);
      if (v >= height) fail(src, it->second, what + " (" + m_str(v) + ") must be shorter than height_m (" + m_str(height) + ")");
      measured.length_m[index(s)] = v;
    }
  }
  for (const char* key : {"shoulder_width_m", "hip_width_m"}) {
    const Entry e = lookup(root, key);
    if (!e) continue;
    const double w = positive(src, e.value, key, &e.key);
    if (w >= height) fail(src, e.value, std::string(key) + " (" + m_str(w) + ") must be smaller than height_m (" + m_str(height) + ")");
    (std::string_view(key) == "shoulder_width_m" ? measured.shoulder_width_m : measured.hip_width_m) = w;
  }

  BodyModel model;
  try {
    model = make_body_model(height, measured, subject);
  } catch (const std::invalid_argument& e) {
    throw InputError(src, e.what());
  }
  // Which joint each segment's tip reaches is geometry of the built model: taken before the
  // tree may re-parent a joint.
  const auto distal = distal_joints(model);
  if (const Entry e = lookup(root, "tree")) apply_tree(src, e, model);
  if (const Entry e = lookup(root, "joint_centres_m")) apply_joint_centres(src, e, distal, model);
  if (const auto why = validate(model)) throw InputError(src, "inconsistent body model: " + *why);
  return model;
}

BodyModel load_body_model(const std::string& path) { return parse_body_model(read_file(path), path); }

}  // namespace twistmocap::io
