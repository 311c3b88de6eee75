// The fusion node's loop. Callbacks (middleware thread) push into three queues under one
// mutex; run() swaps them out, feeds each subject's FrameAssembler, and for every released
// frame: calibrator (while calibrating), FrameSolver (once calibrated), Skeleton; Status on
// change and periodically; Calibration whenever a new one is in force.

#include "twistmocap/nodes/fusion_node.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"

namespace twistmocap::nodes {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr std::int64_t kMinStatusGapNs = 100'000'000;  // on-change Status at most every 100 ms

bus::SegmentCalibrationStatus wire_status(SegmentCalibrationStatus s) {
  switch (s) {
    case SegmentCalibrationStatus::NoSensor: return bus::SegmentCalibrationStatus::NoSensor;
    case SegmentCalibrationStatus::Calibrated: return bus::SegmentCalibrationStatus::Calibrated;
    default: return bus::SegmentCalibrationStatus::Failed;
  }
}

/// parent_R_child = exp(θ ω̂) with θ ∈ [0, π] (paper §III): angle and unit axis.
void twist_of(const Eigen::Quaterniond& q_in, bus::JointState& j) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  j.twist_angle_deg = 2.0 * std::atan2(s, q.w()) * kRadToDeg;
  j.twist_axis = s > 1e-12 ? bus::to_wire(Eigen::Vector3d(v / s)) : bus::Vector3{0.0, 0.0, 1.0};
}

}  // namespace

struct FusionNode::Impl {
  // --- constant after construction
  BodyModel model;
  SensorMap map;
  FusionNodeParams params;
  Clock clock;
  std::vector<SensorId> expected;            // mapped sensors in SegmentId order
  std::vector<SegmentId> expected_segment;   // their segments
  std::optional<SegmentId> trunk;            // for re-zero heading: torso, else pelvis

  // --- endpoints (writers before readers: a callback never sees a half-built node)
  std::unique_ptr<bus::Writer<bus::Skeleton>> skeleton_writer;
  std::unique_ptr<bus::Writer<bus::Calibration>> calibration_writer;
  std::unique_ptr<bus::Writer<bus::Status>> status_writer;
  std::unique_ptr<bus::Reader<bus::ImuSample>> imu_reader;
  std::unique_ptr<bus::Reader<bus::Command>> command_reader;

  // --- queues, filled on the middleware thread
  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::vector<bus::ImuSample> samples_in;
  std::vector<bus::Command> commands_in;
  std::vector<bus::ReaderEvent> events_in;
  bool stop = false;

  // --- per subject, owned by run()
  struct SensorTrack {
    std::uint32_t filter_flags = 0;
    std::int64_t last_stamp_ns = 0;
    std::uint32_t deadline_missed = 0;
    bool alive = false, stale = false, seen = false;
  };
  struct Subject {
    std::uint32_t id = 0;
    FrameAssembler assembler;
    std::vector<SensorTrack> tracks;  // per expected sensor
    std::optional<Calibrator> calibrator;
    bus::CalibrationPose calibrating_pose = bus::CalibrationPose::None;
    std::optional<Calibration> calibration;
    bus::CalibrationPose calibration_pose = bus::CalibrationPose::None;
    std::optional<FrameSolver> solver;
    std::uint64_t calibration_seq = 0;
    std::optional<Eigen::Quaterniond> trunk_earth_R_sensor;
    std::uint64_t frames = 0;
    std::uint64_t samples = 0, rejected = 0;
    bus::FusionState state = bus::FusionState::WaitingForSensors;
    std::int64_t last_status_ns = 0;
    bool status_dirty = true;
    std::optional<bus::Status> last_status;
    std::map<std::uint32_t, std::uint64_t> last_command_seq;  // per command source
    Subject(std::uint32_t i, std::vector<SensorId> expected, const FrameAssemblerParams& p)
        : id(i), assembler(expected, p), tracks(expected.size()) {}
  };
  std::map<std::uint32_t, Subject> subjects;

  // --- scratch, reused per frame
  std::vector<SensorReading> readings;
  SkeletonFrame frame;
  bus::Skeleton skeleton;

  // --- counters (read by counters() from other threads)
  mutable std::mutex counters_mutex;
  FusionCounters counters;
  std::uint64_t samples_received = 0, samples_ignored = 0, write_failures = 0, high_water = 0;

  std::optional<std::size_t> slot(SensorId s) const {
    for (std::size_t i = 0; i < expected.size(); ++i)
      if (expected[i] == s) return i;
    return std::nullopt;
  }

  Subject& subject(std::uint32_t id) {
    auto it = subjects.find(id);
    if (it != subjects.end()) return it->second;
    Subject& s = subjects.try_emplace(id, id, expected, params.assembler).first->second;
    if (params.auto_calibrate) begin_calibration(s, bus::CalibrationPose::AutoStill, 0.0);
    return s;
  }

  void begin_calibration(Subject& s, bus::CalibrationPose pose, double hold_s) {
    CalibrationProcedure proc;
    proc.first = pose == bus::CalibrationPose::TPose ? CalibrationPose::TPose : CalibrationPose::NPose;
    proc.second = pose == bus::CalibrationPose::TPose ? CalibrationPose::NPose : CalibrationPose::TPose;
    CalibratorParams cp = params.calibrator;
    if (hold_s > 0.0) cp.still_duration_ns = static_cast<std::int64_t>(hold_s * 1e9);
    s.calibrator.emplace(map, proc, cp);
    s.calibrating_pose = pose;
    s.status_dirty = true;
  }

  void publish_calibration(Subject& s, const std::optional<CalibrationReport>& report) {
    bus::Calibration c;
    c.subject_id = s.id;
    c.source_id = params.source_id;
    c.sequence_number = ++s.calibration_seq;
    c.stamp_ns = clock();
    c.pose = s.calibration ? s.calibration_pose : bus::CalibrationPose::None;
    for (std::size_t k = 0; k < kSegmentCount; ++k) {
      auto& out = c.segments[k];
      const auto sensor = map.sensor_on(static_cast<SegmentId>(k));
      out.sensor_id = sensor.value_or(0);
      out.status = sensor ? bus::SegmentCalibrationStatus::Pending : bus::SegmentCalibrationStatus::NoSensor;
      if (report) out.status = wire_status(report->segments[k].status);
      if (s.calibration && s.calibration->segments[k]) {
        out.sensor_R_segment = bus::to_wire(s.calibration->segments[k]->sensor_R_segment);
        out.world_R_earth = bus::to_wire(s.calibration->segments[k]->world_R_earth);
        if (!report) out.status = bus::SegmentCalibrationStatus::Calibrated;
      }
    }
    calibration_writer->write(c);
    s.status_dirty = true;
  }

  void set_calibration(Subject& s, Calibration c, bus::CalibrationPose pose, const std::optional<CalibrationReport>& report) {
    s.calibration = std::move(c);
    s.calibration_pose = pose;
    s.solver.emplace(model, map, *s.calibration, params.solver);
    publish_calibration(s, report);
  }

  void on_calibrator_done(Subject& s) {
    const CalibrationReport report = *s.calibrator->result();
    const bus::CalibrationPose pose = s.calibrating_pose;
    s.calibrator.reset();
    s.calibrating_pose = bus::CalibrationPose::None;
    const bool any = std::any_of(report.calibration.segments.begin(), report.calibration.segments.end(),
                                 [](const auto& c) { return c.has_value(); });
    if (report.facing_resolved && any) {
      set_calibration(s, report.calibration, pose, report);
    } else if (params.auto_calibrate || pose == bus::CalibrationPose::AutoStill) {
      begin_calibration(s, pose, 0.0);  // try again with the next still poses
    }
  }

  void handle_command(const bus::Command& cmd) {
    // A command may come before the subject's first sample (calibrate, then switch the
    // sensors on): it creates the subject, unless this fusion serves other subjects only.
    if (!params.subjects.empty() &&
        std::find(params.subjects.begin(), params.subjects.end(), cmd.subject_id) == params.subjects.end())
      return;
    Subject& s = subject(cmd.subject_id);
    auto [seq_it, fresh] = s.last_command_seq.try_emplace(cmd.source_id, cmd.sequence_number);
    if (!fresh) {
      if (cmd.sequence_number <= seq_it->second) return;  // repeat
      seq_it->second = cmd.sequence_number;
    }
    switch (cmd.kind) {
      case bus::CommandKind::StartTPoseCalibration:
        begin_calibration(s, bus::CalibrationPose::TPose, cmd.hold_s);
        break;
      case bus::CommandKind::StartNPoseCalibration:
        begin_calibration(s, bus::CalibrationPose::NPose, cmd.hold_s);
        break;
      case bus::CommandKind::ReZeroHeading:
        if (s.calibration && trunk && s.trunk_earth_R_sensor)
          if (auto c = rezero_heading(*s.calibration, *trunk, *s.trunk_earth_R_sensor))
            set_calibration(s, *c, s.calibration_pose, std::nullopt);
        break;
      case bus::CommandKind::ResetCalibration:
        s.calibration.reset();
        s.solver.reset();
        s.calibrator.reset();
        s.calibrating_pose = bus::CalibrationPose::None;
        publish_calibration(s, std::nullopt);
        if (params.auto_calibrate) begin_calibration(s, bus::CalibrationPose::AutoStill, 0.0);
        break;
      case bus::CommandKind::RequestStatus:
        s.status_dirty = true;
        s.last_status_ns = 0;
        break;
      case bus::CommandKind::None:
        break;
    }
  }

  void handle_event(const bus::ReaderEvent& e) {
    using K = bus::ReaderEventKind;
    if (e.kind != K::DeadlineMissed && e.kind != K::InstanceNoWriters && e.kind != K::InstanceDisposed) return;
    auto it = subjects.find(e.key.subject_id);
    if (it == subjects.end()) return;
    const auto i = slot(e.key.sensor_id);
    if (!i) return;
    auto& t = it->second.tracks[*i];
    if (e.kind == K::DeadlineMissed) ++t.deadline_missed;
    else t.alive = false;
    it->second.status_dirty = true;
  }

  void handle_sample(const bus::ImuSample& m, std::int64_t now) {
    ++samples_received;
    if (!params.subjects.empty() &&
        std::find(params.subjects.begin(), params.subjects.end(), m.subject_id) == params.subjects.end()) {
      ++samples_ignored;
      return;
    }
    const auto i = slot(m.sensor_id);
    if (!i && !subjects.count(m.subject_id)) {
      ++samples_ignored;  // nothing to attribute an unknown sensor to yet
      return;
    }
    Subject& s = subject(m.subject_id);
    ++s.samples;
    const SampleVerdict v = s.assembler.add(m.sensor_id, m.sequence_number, m.sensor_stamp_ns, m.publish_stamp_ns,
                                            bus::to_eigen(m.earth_R_sensor), now);
    if (v != SampleVerdict::Accepted) {
      ++s.rejected;
      s.status_dirty = true;
      return;
    }
    auto& t = s.tracks[*i];
    t.filter_flags = m.filter_flags;
    t.last_stamp_ns = m.sensor_stamp_ns;
    if (!t.alive || !t.seen) s.status_dirty = true;
    t.alive = t.seen = true;
  }

  bus::FusionState state_of(const Subject& s, bool any_stale) const {
    for (const auto& t : s.tracks)
      if (!t.seen) return bus::FusionState::WaitingForSensors;
    if (s.calibrator) return bus::FusionState::Calibrating;
    if (!s.solver) return bus::FusionState::Uncalibrated;
    return any_stale ? bus::FusionState::Degraded : bus::FusionState::Tracking;
  }

  void process_frame(Subject& s, const AssembledFrame& f) {
    readings.clear();
    bool any_stale = false;
    std::int64_t oldest = 0, newest = 0, first_pub = 0;
    bool have_stamp = false;
    std::array<bool, kSegmentCount> seg_stale{};
    for (std::size_t i = 0; i < f.readings.size(); ++i) {
      const AssembledReading& r = f.readings[i];
      auto& t = s.tracks[i];
      const bool usable = r.quality == ReadingQuality::Interpolated || r.quality == ReadingQuality::Held;
      const bool stale = !usable;
      if (stale != t.stale) s.status_dirty = true;
      t.stale = stale;
      seg_stale[index(expected_segment[i])] = stale;
      any_stale |= stale;
      if (!usable) continue;
      readings.push_back({r.sensor, r.earth_R_sensor});
      if (trunk && expected_segment[i] == *trunk) s.trunk_earth_R_sensor = r.earth_R_sensor;
      if (s.calibrator) s.calibrator->add(r.sensor, f.stamp_ns, r.earth_R_sensor);
      if (!have_stamp) oldest = newest = r.sample_stamp_ns;
      oldest = std::min(oldest, r.sample_stamp_ns);
      newest = std::max(newest, r.sample_stamp_ns);
      first_pub = have_stamp ? std::min(first_pub, r.sample_publish_ns) : r.sample_publish_ns;
      have_stamp = true;
    }
    if (s.calibrator && s.calibrator->result()) on_calibrator_done(s);

    const bus::FusionState state = state_of(s, any_stale);
    if (state != s.state) s.status_dirty = true;
    s.state = state;

    bus::Skeleton& k = skeleton;
    k = bus::Skeleton{};
    k.subject_id = s.id;
    k.source_id = params.source_id;
    k.frame_sequence = f.sequence;
    k.frame_stamp_ns = f.stamp_ns;
    k.oldest_sensor_stamp_ns = oldest;
    k.newest_sensor_stamp_ns = newest;
    k.first_sample_publish_stamp_ns = first_pub ? first_pub : f.newest_sample_publish_ns;
    k.fusion_state = state;
    k.calibrated = s.solver.has_value();
    for (std::size_t seg = 0; seg < kSegmentCount; ++seg) k.segments[seg].stale = seg_stale[seg];
    if (s.solver) {
      s.solver->solve(f.stamp_ns, readings, frame);
      for (std::size_t seg = 0; seg < kSegmentCount; ++seg) {
        const SegmentState& st = frame.segments[seg];
        auto& out = k.segments[seg];
        out.world_p_segment = bus::to_wire(Eigen::Vector3d(st.world_T_segment.translation()));
        out.world_R_segment = bus::to_wire(Eigen::Quaterniond(st.world_T_segment.rotation()).normalized());
        out.valid = st.validity != Validity::Invalid && st.position_validity != Validity::Invalid;
      }
      for (std::size_t j = 0; j < kJointCount; ++j) {
        const auto jid = static_cast<JointId>(j);
        auto& out = k.joints[j];
        out.world_p_joint = bus::to_wire(frame.joint_position[j]);
        out.position_valid = frame.joint_position_validity[j] != Validity::Invalid;
        const bool angles_ok = frame.angle_validity[j] != Validity::Invalid;
        const IsbJointView v = isb_joint(frame.isb, jid);
        out.isb_first_deg = v.deg[0];
        out.isb_second_deg = v.deg[1];
        out.isb_third_deg = v.deg[2];
        out.isb_gimbal_lock = v.gimbal_lock;
        out.isb_valid = angles_ok;
        if (const double* d = inter_segment_angle(frame.inter_segment, jid)) {
          out.inter_segment_deg = *d;
          out.inter_segment_valid = angles_ok;
        }
        twist_of(frame.parent_R_child[j], out);
        out.twist_valid = angles_ok;
      }
    }
    k.fusion_publish_stamp_ns = clock();
    if (skeleton_writer->write(k)) ++s.frames;
    else ++write_failures;
  }

  bus::Status make_status(const Subject& s, std::int64_t now) const {
    bus::Status st;
    st.subject_id = s.id;
    st.source_id = params.source_id;
    st.stamp_ns = now;
    st.fusion_state = s.state;
    st.frames_published = s.frames;
    st.frames_incomplete = s.assembler.frames_incomplete();
    const auto& counters = s.assembler.counters();
    st.rejected_unknown_sensor = counters.back().by_verdict[static_cast<std::size_t>(SampleVerdict::UnknownSensor)];
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const auto& c = counters[i].by_verdict;
      auto at = [&](SampleVerdict v) { return c[static_cast<std::size_t>(v)]; };
      bus::SensorHealth& h = st.sensors[index(expected_segment[i])];
      const auto& t = s.tracks[i];
      h.sensor_id = expected[i];
      h.present = true;
      h.received = counters[i].received();
      h.accepted = at(SampleVerdict::Accepted);
      h.rejected_nan = at(SampleVerdict::NonFinite);
      h.rejected_non_unit = at(SampleVerdict::NonUnit);
      h.rejected_sequence = at(SampleVerdict::Duplicate) + at(SampleVerdict::OutOfOrder);
      h.rejected_future_stamp = at(SampleVerdict::FutureStamp);
      h.deadline_missed = t.deadline_missed;
      h.stale = t.stale || !t.seen;
      h.alive = t.alive;
      h.filter_flags = t.filter_flags;
      h.last_sensor_stamp_ns = t.last_stamp_ns;
    }
    return st;
  }

  void maybe_publish_status(Subject& s, std::int64_t now) {
    const auto period = static_cast<std::int64_t>(params.status_period_s * 1e9);
    const bool due = now - s.last_status_ns >= period;
    const bool change = s.status_dirty && now - s.last_status_ns >= kMinStatusGapNs;
    if (!due && !change) return;
    status_writer->write(make_status(s, now));
    s.last_status_ns = now;
    s.status_dirty = false;
  }

  /// Nanoseconds until something is due (a frame's bounded wait, a Status), capped.
  std::int64_t next_wake(std::int64_t now) const {
    std::int64_t wake = now + 100'000'000;
    const auto period = static_cast<std::int64_t>(params.status_period_s * 1e9);
    for (const auto& [id, s] : subjects) {
      // A due time already past after poll() means "no data to make the frame from": a new
      // sample wakes us then; do not spin.
      if (auto t = s.assembler.next_frame_time(); t && *t + params.assembler.max_wait_ns > now)
        wake = std::min(wake, *t + params.assembler.max_wait_ns);
      wake = std::min(wake, s.last_status_ns + (s.status_dirty ? kMinStatusGapNs : period));
    }
    return std::max<std::int64_t>(wake - now, 0);
  }

  void publish_counters() {
    std::lock_guard lock(counters_mutex);
    counters.samples_received = samples_received;
    counters.samples_ignored = samples_ignored;
    counters.skeleton_write_failures = write_failures;
    counters.queue_high_water = high_water;
    for (const auto& [id, s] : subjects) {
      auto& c = counters.subjects[id];
      c.samples = s.samples;
      c.rejected = s.rejected;
      c.frames = s.frames;
      c.frames_incomplete = s.assembler.frames_incomplete();
      c.calibrations = s.calibration_seq;
      c.calibrated = s.solver.has_value();
      c.state = s.state;
    }
  }
};

FusionNode::FusionNode(bus::Participant& participant, BodyModel model, SensorMap sensors, FusionNodeParams params,
                       Clock clock)
    : impl_(std::make_unique<Impl>()), params_(std::move(params)) {
  if (auto why = validate(model)) throw std::invalid_argument("fusion node: body model: " + *why);
  if (sensors.size() == 0) throw std::invalid_argument("fusion node: the sensor map is empty");
  if (!(params_.status_period_s > 0.0)) throw std::invalid_argument("fusion node: status period must be > 0 s");
  if (!(params_.assembler.frame_rate_hz > 0.0)) throw std::invalid_argument("fusion node: frame rate must be > 0 Hz");
  Impl& I = *impl_;
  I.model = std::move(model);
  I.map = sensors;
  I.params = params_;
  I.clock = std::move(clock);
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (auto id = sensors.sensor_on(static_cast<SegmentId>(s))) {
      I.expected.push_back(*id);
      I.expected_segment.push_back(static_cast<SegmentId>(s));
    }
  if (sensors.sensor_on(SegmentId::Torso)) I.trunk = SegmentId::Torso;
  else if (sensors.sensor_on(SegmentId::Pelvis)) I.trunk = SegmentId::Pelvis;

  bus::WriterOptions sk;
  sk.ownership_strength = params_.ownership_strength;
  sk.topic_name = params_.skeleton_topic;
  I.skeleton_writer = participant.make_writer<bus::Skeleton>(sk);
  bus::WriterOptions cal;
  cal.topic_name = params_.calibration_topic;
  I.calibration_writer = participant.make_writer<bus::Calibration>(cal);
  bus::WriterOptions st;
  st.topic_name = params_.status_topic;
  I.status_writer = participant.make_writer<bus::Status>(st);

  bus::ReaderOptions<bus::ImuSample> imu;
  imu.topic_name = params_.imu_topic;
  imu.on_sample = [&I](const bus::ImuSample& m) {
    {
      std::lock_guard lock(I.queue_mutex);
      I.samples_in.push_back(m);
    }
    I.queue_cv.notify_one();
  };
  imu.on_event = [&I](const bus::ReaderEvent& e) {
    {
      std::lock_guard lock(I.queue_mutex);
      I.events_in.push_back(e);
    }
    I.queue_cv.notify_one();
  };
  I.imu_reader = participant.make_reader<bus::ImuSample>(imu);
  bus::ReaderOptions<bus::Command> cmd;
  cmd.topic_name = params_.command_topic;
  cmd.on_sample = [&I](const bus::Command& c) {
    {
      std::lock_guard lock(I.queue_mutex);
      I.commands_in.push_back(c);
    }
    I.queue_cv.notify_one();
  };
  I.command_reader = participant.make_reader<bus::Command>(cmd);
}

FusionNode::~FusionNode() {
  stop();
  join();
  // Readers first: no callback may run into a node being destroyed.
  impl_->command_reader.reset();
  impl_->imu_reader.reset();
}

void FusionNode::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void FusionNode::stop() {
  {
    std::lock_guard lock(impl_->queue_mutex);
    impl_->stop = true;
  }
  impl_->queue_cv.notify_all();
}

void FusionNode::join() {
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

FusionCounters FusionNode::counters() const {
  std::lock_guard lock(impl_->counters_mutex);
  return impl_->counters;
}

void FusionNode::run() {
  Impl& I = *impl_;
  std::vector<bus::ImuSample> samples;
  std::vector<bus::Command> commands;
  std::vector<bus::ReaderEvent> events;
  while (true) {
    {
      std::unique_lock lock(I.queue_mutex);
      const auto wait = std::chrono::nanoseconds(I.next_wake(I.clock()));
      I.queue_cv.wait_for(lock, wait, [&] {
        return I.stop || !I.samples_in.empty() || !I.commands_in.empty() || !I.events_in.empty();
      });
      if (I.stop) break;
      samples.swap(I.samples_in);
      commands.swap(I.commands_in);
      events.swap(I.events_in);
    }
    I.high_water = std::max<std::uint64_t>(I.high_water, samples.size());
    const std::int64_t now = I.clock();
    for (const auto& c : commands) I.handle_command(c);
    for (const auto& m : samples) I.handle_sample(m, now);
    for (const auto& e : events) I.handle_event(e);
    samples.clear();
    commands.clear();
    events.clear();
    const std::int64_t t = I.clock();
    for (auto& [id, s] : I.subjects) {
      while (auto f = s.assembler.poll(t)) I.process_frame(s, *f);
      I.maybe_publish_status(s, t);
    }
    I.publish_counters();
  }
  I.publish_counters();
}

}  // namespace twistmocap::nodes
