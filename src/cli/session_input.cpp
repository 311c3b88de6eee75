// `process SESSION.mcap` (session_input.hpp): loading a session, solving it with the recorded
// calibration the way the live fusion did, and checking the result against the live skeletons.

#include "session_input.hpp"


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <tuple>

#include <fmt/format.h>

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/lie/units.hpp"
#include "twistmocap/io/body_model_yaml.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/sensor_map_yaml.hpp"
#include "twistmocap/io/skeleton_csv.hpp"
#include "twistmocap/nodes/fusion_messages.hpp"

namespace twistmocap::cli {

bool is_session_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[8] = {};
  return f.read(magic, sizeof magic) && std::string_view(magic, 8) == std::string_view("\x89MCAP0\r\n", 8);
}

SessionInput load_session_input(const std::string& path, std::optional<std::uint32_t> subject) {
  const nodes::SessionContents s = nodes::read_session(path);
  SessionInput in;
  in.metadata = s.metadata;
  in.truncated = s.truncated;
  in.truncation_reason = s.truncation_reason;
  std::vector<std::uint32_t> subjects;
  for (const auto& r : s.imu)
    if (std::find(subjects.begin(), subjects.end(), r.message.subject_id) == subjects.end())
      subjects.push_back(r.message.subject_id);
  if (subjects.empty()) throw io::InputError(path, "no IMU samples in the session");
  if (subject) {
    if (std::find(subjects.begin(), subjects.end(), *subject) == subjects.end())
      throw io::InputError(path, "no IMU samples of subject " + std::to_string(*subject) + " in the session");
    in.subject_id = *subject;
  } else if (subjects.size() > 1) {
    std::string list;
    for (auto id : subjects) list += (list.empty() ? "" : ", ") + std::to_string(id);
    throw io::InputError(path, "the session holds subjects " + list + ": choose one with --subject-id");
  } else {
    in.subject_id = subjects.front();
  }
  in.samples = nodes::imu_by_sensor(s, in.subject_id);
  for (const auto& [sensor, v] : in.samples) {
    QuaternionStream q;
    q.sensor = sensor;
    RawStream raw;
    raw.sensor = sensor;
    bool all_raw = true;
    for (const bus::ImuSample& m : v) {
      if (!q.t_ns.empty() && m.sensor_stamp_ns <= q.t_ns.back()) continue;  // streams need increasing stamps
      q.t_ns.push_back(m.sensor_stamp_ns);
      q.earth_R_sensor.push_back(bus::to_eigen(m.earth_R_sensor));
      all_raw = all_raw && m.has_gyro && m.has_acc && m.has_mag;
      if (all_raw) {
        raw.t_ns.push_back(m.sensor_stamp_ns);
        raw.samples.push_back({bus::to_eigen(m.gyro_rad_s), bus::to_eigen(m.acc_m_s2), bus::to_eigen(m.mag_uT)});
      }
    }
    in.quaternions.push_back(std::move(q));
    if (all_raw) in.raw.push_back(std::move(raw));
  }
  if (in.raw.size() != in.quaternions.size()) in.raw.clear();
  for (const auto& r : s.calibrations) {
    if (r.message.subject_id != in.subject_id) continue;
    const bool any = std::any_of(r.message.segments.begin(), r.message.segments.end(), [](const auto& seg) {
      return seg.status == bus::SegmentCalibrationStatus::Calibrated;
    });
    if (any && (!in.calibration || r.message.stamp_ns >= in.calibration->stamp_ns)) in.calibration = r.message;
  }
  for (const auto& r : s.skeletons)
    if (r.message.subject_id == in.subject_id) in.live_skeletons.push_back(r.message);
  return in;
}

Subject session_subject(const SessionInput& in, const SubjectOptions& o, const std::string& path) {
  Subject s;
  if (o.height_m) s.model = make_body_model(*o.height_m);
  else if (!o.body_file.empty()) s.model = io::load_body_model(o.body_file);
  else if (in.metadata && !in.metadata->body_model_yaml.empty())
    s.model = io::parse_body_model(in.metadata->body_model_yaml, path + " (body model in the session record)");
  else s.model = make_body_model(SubjectOptions::kDefaultHeightM);
  if (!o.sensors_file.empty()) s.sensors = io::load_sensor_map(o.sensors_file);
  else if (in.metadata && !in.metadata->sensor_map_yaml.empty())
    s.sensors = io::parse_sensor_map(in.metadata->sensor_map_yaml, path + " (sensor map in the session record)");
  else s.sensors = default_sensor_map();
  return s;
}

Calibration to_core(const bus::Calibration& c) {
  Calibration out;
  for (std::size_t k = 0; k < kSegmentCount; ++k) {
    const bus::SegmentCalibration& seg = c.segments[k];
    if (seg.status != bus::SegmentCalibrationStatus::Calibrated) continue;
    out.segments[k] = SensorCalibration{seg.sensor_id, bus::to_eigen(seg.sensor_R_segment), bus::to_eigen(seg.world_R_earth)};
  }
  return out;
}

std::size_t solve_recorded(const BodyModel& model, const SensorMap& map, const Calibration& calibration,
                           const std::map<std::uint32_t, std::vector<bus::ImuSample>>& samples,
                           const FrameAssemblerParams& assembler_params, const FrameSolverParams& solver_params,
                           const std::function<void(const SkeletonFrame&, bool complete)>& sink) {
  // The mapped sensors in SegmentId order, as SubjectFusion hands them to its assembler.
  std::vector<SensorId> expected;
  for (std::size_t k = 0; k < kSegmentCount; ++k)
    if (auto id = map.sensor_on(static_cast<SegmentId>(k))) expected.push_back(*id);
  // No arrival times offline (now = the sample's stamp): stamps are used as recorded, never
  // mapped by the clock offset estimate (docs/time-sync.md).
  FrameAssemblerParams offline = assembler_params;
  offline.clock_offset.enabled = false;
  FrameAssembler assembler(expected, offline);
  const FrameSolver solver(model, map, calibration, solver_params);
  // Every mapped sample in stamp order: the assembler then holds, when a frame's last sensor
  // reports at or after its time, exactly the samples the live one held to read it.
  struct Item {
    std::int64_t stamp;
    SensorId sensor;
    const bus::ImuSample* sample;
  };
  std::vector<Item> order;
  for (const auto& [sensor, v] : samples)
    if (map.segment_of(sensor))
      for (const auto& s : v) order.push_back({s.sensor_stamp_ns, sensor, &s});
  std::sort(order.begin(), order.end(),
            [](const Item& a, const Item& b) { return std::tie(a.stamp, a.sensor) < std::tie(b.stamp, b.sensor); });
  std::vector<SensorReading> readings;
  SkeletonFrame frame;
  std::size_t frames = 0;
  const auto release = [&](const AssembledFrame& f) {
    readings.clear();
    for (const AssembledReading& r : f.readings)
      if (r.quality == ReadingQuality::Interpolated || r.quality == ReadingQuality::Held)
        readings.push_back({r.sensor, r.earth_R_sensor});
    solver.solve(f.stamp_ns, readings, frame);
    sink(frame, f.complete);
    ++frames;
  };
  for (const Item& it : order) {
    const bus::ImuSample& s = *it.sample;
    // "now" = the sample's own stamp: never a future stamp, and a frame is released only when it
    // is complete (its bounded wait on this clock has not run out).
    assembler.add(it.sensor, s.sequence_number, s.sensor_stamp_ns, s.publish_stamp_ns, bus::to_eigen(s.earth_R_sensor),
                  s.sensor_stamp_ns);
    while (const auto t = assembler.next_frame_time()) {
      const auto f = assembler.poll(*t);
      if (!f) break;
      release(*f);
    }
  }
  // The frames after the last complete one: released as the live fusion would after its wait.
  while (const auto t = assembler.next_frame_time()) {
    const auto f = assembler.poll(*t + assembler_params.max_wait_ns);
    if (!f) break;
    release(*f);
  }
  return frames;
}

namespace {

/// The earliest sensor stamp of the session's streams (the offline pipeline's time origin).
std::int64_t first_stamp(const SessionInput& in) {
  std::int64_t t = std::numeric_limits<std::int64_t>::max();
  for (const auto& q : in.quaternions)
    if (!q.t_ns.empty()) t = std::min(t, q.t_ns.front());
  return t == std::numeric_limits<std::int64_t>::max() ? 0 : t;
}

bool fully_valid(const bus::Skeleton& k) {
  if (!k.calibrated || k.oldest_sensor_stamp_ns < k.frame_stamp_ns) return false;
  for (const auto& s : k.segments)
    if (!s.valid || s.stale) return false;
  for (const auto& j : k.joints)
    if (!j.isb_valid || !j.position_valid) return false;
  return true;
}

}  // namespace

LiveComparison::LiveComparison(const std::vector<bus::Skeleton>& live, const bus::Calibration& calibration) {
  for (const auto& k : live)
    if (fully_valid(k) && k.fusion_publish_stamp_ns >= calibration.stamp_ns) live_.push_back(k);
  std::stable_sort(live_.begin(), live_.end(),
                   [](const bus::Skeleton& a, const bus::Skeleton& b) { return a.frame_stamp_ns < b.frame_stamp_ns; });
}

void LiveComparison::add(const SkeletonFrame& frame) {
  while (next_ < live_.size() && live_[next_].frame_stamp_ns < frame.stamp_ns) ++next_;
  if (next_ >= live_.size() || live_[next_].frame_stamp_ns != frame.stamp_ns) return;
  const bus::Skeleton& live = live_[next_];
  // The frame in the live fusion's own message form (its conversion, fusion_messages.hpp).
  FusedFrame f;
  f.calibrated = true;
  f.solved = frame;
  bus::Skeleton k;
  nodes::to_message(f, {live.subject_id, live.source_id}, k);
  const auto d3 = [](const bus::Vector3& a, const bus::Vector3& b) {
    return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
  };
  const auto dq = [](const bus::Quaternion& a, const bus::Quaternion& b) {
    const double same = std::max({std::abs(a.w - b.w), std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
    const double flip = std::max({std::abs(a.w + b.w), std::abs(a.x + b.x), std::abs(a.y + b.y), std::abs(a.z + b.z)});
    return std::min(same, flip);  // q and −q are one rotation
  };
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    max_pose_ = std::max({max_pose_, d3(k.segments[s].world_p_segment, live.segments[s].world_p_segment),
                          dq(k.segments[s].world_R_segment, live.segments[s].world_R_segment)});
  }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto& a = k.joints[j];
    const auto& b = live.joints[j];
    max_pose_ = std::max(max_pose_, d3(a.world_p_joint, b.world_p_joint));
    max_angle_ = std::max({max_angle_, std::abs(a.isb_first_deg - b.isb_first_deg),
                           std::abs(a.isb_second_deg - b.isb_second_deg), std::abs(a.isb_third_deg - b.isb_third_deg),
                           std::abs(a.inter_segment_deg - b.inter_segment_deg),
                           std::abs(a.twist_angle_deg - b.twist_angle_deg)});
  }
  ++compared_;
  ++next_;
}

void add_session_process_options(CLI::App& cmd, SessionProcessOptions& o) {
  const std::string g = "Session input (SESSION.mcap from `twistmocap record`)";
  cmd.add_option("--subject-id", o.subject_id, "Which subject of the session (default: the only one)")->group(g);
  cmd.add_option("--calibration", o.calibration,
                 "recorded: the calibration the live fusion used, frames at the live frame times (reproduces the "
                 "live skeletons) | poses: found in the data as for CSV input. Default: recorded when the session "
                 "holds one")
      ->check(CLI::IsMember({"recorded", "poses"}))
      ->group(g);
}

int run_process_session(const std::string& path, const std::string& out, const SubjectOptions& subject,
                        const OfflinePipelineParams& params, bool want_raw, const SessionProcessOptions& o,
                        const ExportOptions& exports, bool quiet) {
  const SessionInput in = load_session_input(path, o.subject_id);
  const auto [model, map] = session_subject(in, subject, path);
  std::vector<SkeletonFrame> kept;  // only when exports are asked for (they need every frame)
  const auto export_all = [&](std::int64_t calibration_end_ns) {
    if (!exports.any()) return;
    for (const auto& f : write_exports(exports, model, kept, calibration_end_ns))
      if (!quiet) fmt::print("exported {}\n", f);
  };
  if (in.truncated)
    fmt::print(stderr, "process: warning: {} was cut short ({}); using what it holds (`twistmocap recover` "
                       "completes it)\n", path, in.truncation_reason);
  const bool recorded = o.calibration == "recorded" || (o.calibration.empty() && in.calibration);
  if (recorded && !in.calibration)
    throw io::InputError(path, "no recorded calibration of subject " + std::to_string(in.subject_id) +
                                   " (use --calibration poses)");
  std::string csv = io::skeleton_csv_header();
  csv += '\n';
  std::size_t frames = 0;
  if (recorded) {
    // Frames before the live fusion's first frame solved with this calibration were its
    // calibration phase.
    std::int64_t first_live = std::numeric_limits<std::int64_t>::max();
    for (const auto& k : in.live_skeletons)
      if (k.calibrated && k.fusion_publish_stamp_ns >= in.calibration->stamp_ns)
        first_live = std::min(first_live, k.frame_stamp_ns);
    LiveComparison check(in.live_skeletons, *in.calibration);
    FrameAssemblerParams ap;
    ap.frame_rate_hz = params.frame_rate_hz;
    std::size_t complete = 0;
    frames = solve_recorded(model, map, to_core(*in.calibration), in.samples, ap, params.solver,
                            [&](const SkeletonFrame& f, bool is_complete) {
                              complete += is_complete;
                              check.add(f);
                              io::append_skeleton_csv_row(csv, f, f.stamp_ns < first_live);
                              if (exports.any()) kept.push_back(f);
                            });
    io::write_text_file(out, csv);
    if (!quiet) {
      fmt::print("processed {} frames of subject {} ({} complete) with the recorded calibration -> {}\n", frames,
                 in.subject_id, complete, out);
      if (check.eligible() > 0)
        fmt::print("live skeletons: {} of {} fully valid live frames reproduced, max difference {:.3g} (poses: m, "
                   "quaternion) {:.3g} deg (angles)\n",
                   check.compared(), check.eligible(), check.max_pose_diff(), check.max_angle_diff_deg());
    }
    export_all(first_live - 1);
    return 0;
  }
  const bool use_raw = want_raw && !in.raw.empty();
  if (want_raw && in.raw.empty())
    throw io::InputError(path, "--input raw: the session's samples do not carry gyro, acc and mag (imu --publish-raw)");
  const FrameSink sink = [&](const SkeletonFrame& f, bool calibration_phase) {
    ++frames;
    io::append_skeleton_csv_row(csv, f, calibration_phase);
    if (exports.any()) kept.push_back(f);
  };
  OfflineResult r;
  try {
    r = use_raw ? run_offline_pipeline(model, map, in.raw, params, {}, sink)
                : run_offline_pipeline(model, map, in.quaternions, params, {}, sink);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(path, e.what());
  }
  for (const auto& p : r.problems) fmt::print(stderr, "process: warning: {}\n", p);
  if (!r.calibrated) {
    fmt::print(stderr, "twistmocap: calibration failed: no still N-pose followed by a still T-pose found in the "
                       "session (docs/offline-pipeline.md)\n");
    return 1;
  }
  io::write_text_file(out, csv);
  if (!quiet)
    fmt::print("processed {} frames of subject {} ({} input), calibration {} at {:.3f} s into the session -> {}\n", frames,
               in.subject_id, use_raw ? "raw" : "quaternion", r.calibration.ok ? "ok" : "with problems",
               static_cast<double>(r.calibration_end_ns - first_stamp(in)) * 1e-9, out);
  export_all(r.calibration_end_ns);
  return 0;
}

}  // namespace twistmocap::cli
