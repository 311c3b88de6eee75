// The fusion node: a thin adapter around one SubjectFusion per subject. Callbacks (middleware
// thread) stamp the arrival and push into three queues under one mutex; spin_once() swaps them
// out, converts, feeds the subjects, and writes what comes out — Skeleton per released frame
// (right after the sample that completed it), Calibration whenever the calibration in force
// changes, Status when due. Calibration is also read (peers' latched ones, adopted when newer:
// hot standby and restarts, docs/failover.md) and, with a state dir, kept on disk.

#include "twistmocap/nodes/fusion_node.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "twistmocap/io/calibration_state.hpp"
#include "twistmocap/nodes/fusion_messages.hpp"

namespace twistmocap::nodes {

struct FusionNode::Impl {
  // --- constant after construction
  FusionNodeParams params;
  Clock clock;
  /// A new subject starts as a copy of this (checked once, at construction).
  std::optional<SubjectFusion> fresh_subject;

  // --- endpoints (writers before readers: a callback never sees a half-built node)
  std::unique_ptr<bus::Writer<bus::Skeleton>> skeleton_writer;
  std::unique_ptr<bus::Writer<bus::Calibration>> calibration_writer;
  std::unique_ptr<bus::Writer<bus::Status>> status_writer;
  std::unique_ptr<bus::Reader<bus::ImuSample>> imu_reader;
  std::unique_ptr<bus::Reader<bus::ImuHubSample>> hub_reader;
  std::unique_ptr<bus::Reader<bus::Command>> command_reader;
  std::unique_ptr<bus::Reader<bus::Calibration>> calibration_reader;

  // --- queues, filled on the middleware thread
  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  /// A sample and when its callback ran (the `receive` and `queue` stages).
  struct Received {
    bus::ImuSample sample;
    std::int64_t received_ns = 0;
  };
  std::vector<Received> samples_in;
  std::vector<bus::Command> commands_in;
  std::vector<bus::Calibration> calibrations_in;
  std::vector<bus::ReaderEvent> events_in;
  bool stop = false;
  /// Per hub instance (subject << 32 | hub): the sensors its last sample carried, for its
  /// reader events. Under queue_mutex.
  std::map<std::uint64_t, std::vector<std::uint32_t>> hub_sensors;
  std::atomic<std::uint64_t> hub_received{0}, hub_rejected{0};

  // --- per subject, owned by the loop
  struct Subject {
    SubjectFusion fusion;
    MessageOrigin origin;
    std::uint64_t frames_written = 0;
    std::uint64_t published_calibration_sequence = 0;  ///< = Calibration messages written
    /// Origin of the calibration in force or of the last reset (should_adopt's `in_force`).
    std::optional<CalibrationOrigin> in_force{};
    /// An adopted calibration, to be announced as it came (its origin unchanged: no ping-pong).
    std::optional<bus::Calibration> adopted{};
    std::uint64_t adopted_count = 0;
  };
  std::map<std::uint32_t, Subject> subjects;
  /// Newest calibration known (state file, peers) of subjects not fused yet: put in force when
  /// the subject's first sample creates it.
  std::map<std::uint32_t, bus::Calibration> pending_calibrations;
  std::uint64_t peer_calibrations_received = 0, peer_calibrations_refused = 0;

  // --- scratch, reused per frame
  std::vector<Received> samples;
  std::vector<bus::Command> commands;
  std::vector<bus::Calibration> calibrations;
  std::vector<bus::ReaderEvent> events;
  FusedFrame frame;
  bus::Skeleton skeleton;

  /// Earliest time at which some subject has a frame (bounded wait) or a Status due without
  /// new input: lowered per touched subject, recomputed over all subjects when reached.
  std::int64_t next_sweep_ns = 0;
  std::int64_t hold_uncalibrated_until_ns = 0;
  std::int64_t counters_published_ns = 0;

  // --- stage timings (read by stage_stats() from other threads)
  mutable std::mutex stages_mutex;
  FusionStageStats stages;

  // --- counters (read by counters() from other threads)
  mutable std::mutex counters_mutex;
  FusionCounters counters;
  std::uint64_t samples_received = 0, samples_ignored = 0, write_failures = 0, high_water = 0;

  bool serves(std::uint32_t subject_id) const {
    return params.subjects.empty() ||
           std::find(params.subjects.begin(), params.subjects.end(), subject_id) != params.subjects.end();
  }

  Subject& subject(std::uint32_t id) {
    auto it = subjects.find(id);
    if (it == subjects.end()) {
      it = subjects.try_emplace(id, Subject{*fresh_subject, {id, params.source_id}}).first;
      if (auto p = pending_calibrations.find(id); p != pending_calibrations.end()) {
        adopt(it->second, p->second);
        pending_calibrations.erase(p);
      }
    }
    return it->second;
  }

  void warn(const std::string& what) const {
    if (params.on_warning) params.on_warning(what);
  }

  /// Puts a newer calibration (should_adopt said so) in force and announces it.
  void adopt(Subject& s, const bus::Calibration& c) {
    const auto cal = calibration_from_message(c);
    if (!cal || !s.fusion.restore_calibration(*cal, start_from_message(c.pose))) {
      ++peer_calibrations_refused;
      return;
    }
    s.adopted = c;
    ++s.adopted_count;
    publish_calibration_if_changed(s);
  }

  /// A Calibration read from the topic (peers', and our own echoed back).
  void handle_calibration(const bus::Calibration& c) {
    ++peer_calibrations_received;
    if (!params.follow_peer_calibration || !serves(c.subject_id)) return;
    if (auto it = subjects.find(c.subject_id); it != subjects.end()) {
      if (should_adopt(c, it->second.in_force)) adopt(it->second, c);
      touched(it->second, clock());
      return;
    }
    const auto p = pending_calibrations.find(c.subject_id);
    if (should_adopt(c, p == pending_calibrations.end() ? std::nullopt : std::optional(origin_of(p->second))))
      pending_calibrations[c.subject_id] = c;
  }

  /// The state dir's calibrations, as if they had come from a peer (the newest wins).
  void load_state() {
    auto loaded = io::read_calibration_states(params.state_dir);
    for (const auto& w : loaded.warnings) warn("calibration state: " + w);
    for (const auto& st : loaded.states) {
      const bus::Calibration c = from_state(st, fresh_subject->map());
      const auto p = pending_calibrations.find(c.subject_id);
      if (serves(c.subject_id) &&
          should_adopt(c, p == pending_calibrations.end() ? std::nullopt : std::optional(origin_of(p->second))))
        pending_calibrations[c.subject_id] = c;
    }
  }

  void save_state(const bus::Calibration& c) {
    if (params.state_dir.empty()) return;
    try {
      if (calibration_from_message(c)) io::write_calibration_state(params.state_dir, to_state(c));
      else io::remove_calibration_state(params.state_dir, c.subject_id);  // a reset
    } catch (const std::exception& e) {
      warn(std::string("calibration state not saved: ") + e.what());
    }
  }

  /// Publishes the calibration in force when it changed since the last Calibration written:
  /// our own with this fusion's origin, an adopted one as it came.
  void publish_calibration_if_changed(Subject& s) {
    if (s.fusion.calibration_sequence() == s.published_calibration_sequence) return;
    s.published_calibration_sequence = s.fusion.calibration_sequence();
    const bus::Calibration c = s.adopted ? *s.adopted : calibration_message(s.fusion, s.origin, clock());
    s.adopted.reset();
    s.in_force = origin_of(c);
    calibration_writer->write(c);
    save_state(c);
    if (params.on_calibration) params.on_calibration(c);
  }

  void handle_command(const bus::Command& c) {
    // A command may come before the subject's first sample (calibrate, then switch the
    // sensors on): it creates the subject, unless this fusion serves other subjects only.
    if (!serves(c.subject_id)) return;
    // Partitioned (scale-out): every fusion sees every Command; only the one that has the
    // subject's samples, or lists it, adopts it (FusionNodeParams::imu_partition).
    if (!params.imu_partition.empty() && !subjects.contains(c.subject_id) &&
        std::find(params.subjects.begin(), params.subjects.end(), c.subject_id) == params.subjects.end())
      return;
    const auto cmd = from_message(c);
    Subject& s = subject(c.subject_id);
    if (cmd) s.fusion.command(*cmd);
    publish_calibration_if_changed(s);
    touched(s, clock());
  }

  /// Feeds one sample to its subject and publishes the frames it makes due at once.
  void handle_sample(const Received& r, std::int64_t now) {
    const bus::ImuSample& m = r.sample;
    ++samples_received;
    const auto it = subjects.find(m.subject_id);
    if (it == subjects.end() && (!serves(m.subject_id) || !fresh_subject->map().segment_of(m.sensor_id))) {
      ++samples_ignored;  // not ours, or an unknown sensor of a subject not seen yet
      return;
    }
    Subject& s = it != subjects.end() ? it->second : subject(m.subject_id);
    const std::int64_t taken = clock();
    s.fusion.add(from_message(m), now);
    publish_frames(s, now, &r, taken);
    touched(s, now);
  }

  /// A subject's deadline may now be earlier than the sweep's.
  void touched(const Subject& s, std::int64_t now) {
    if (auto t = s.fusion.next_deadline(now)) next_sweep_ns = std::min(next_sweep_ns, *t);
  }

  void handle_event(const bus::ReaderEvent& e) {
    using K = bus::ReaderEventKind;
    auto it = subjects.find(e.key.subject_id);
    if (it == subjects.end()) return;
    if (e.kind == K::DeadlineMissed) it->second.fusion.deadline_missed(e.key.sensor_id);
    else if (e.kind == K::InstanceNoWriters || e.kind == K::InstanceDisposed) it->second.fusion.sensor_lost(e.key.sensor_id);
    touched(it->second, clock());
  }

  /// Writes the frames due at `now`. `completing`: the sample just added (taken from the queue
  /// at `taken`); a frame it completed is timed stage by stage.
  void publish_frames(Subject& s, std::int64_t now, const Received* completing = nullptr, std::int64_t taken = 0) {
    while (s.fusion.next_frame(now, frame)) {
      const bool timed = completing != nullptr && frame.completing_sample_publish_ns == completing->sample.publish_stamp_ns;
      const std::int64_t solved = timed ? clock() : 0;
      publish_calibration_if_changed(s);  // a calibration completed with this frame
      if (!frame.calibrated && now < hold_uncalibrated_until_ns) continue;  // FusionNodeParams::hold_uncalibrated_s
      to_message(frame, s.origin, skeleton);
      skeleton.fusion_publish_stamp_ns = clock();
      if (skeleton_writer->write(skeleton)) ++s.frames_written;
      else ++write_failures;
      if (timed) {
        const std::int64_t written = clock();
        std::lock_guard lock(stages_mutex);
        stages.receive.add(stamp_difference(completing->received_ns, completing->sample.publish_stamp_ns));
        stages.queue.add(taken - completing->received_ns);
        stages.solve.add(solved - taken);
        stages.write.add(written - solved);
        ++stages.frames;
        completing = nullptr;  // one frame per completing sample
      }
      if (params.on_skeleton) params.on_skeleton(skeleton);
    }
    if (s.fusion.status_due(now)) {
      status_writer->write(status_message(s.fusion, s.origin, now, s.frames_written));
      s.fusion.status_reported(now);
    }
  }

  /// Frames released by their bounded wait and Status reports, for every subject, once the
  /// earliest deadline is reached; then the next one (capped at 100 ms).
  void sweep(std::int64_t now) {
    if (now < next_sweep_ns) return;
    next_sweep_ns = now + 100'000'000;
    for (auto& [id, s] : subjects) {
      publish_frames(s, now);
      touched(s, now);
    }
  }

  /// How long the loop may sleep without missing a frame's bounded wait or a Status.
  std::int64_t wait_ns(std::int64_t now) const { return std::max<std::int64_t>(next_sweep_ns - now, 0); }

  void publish_counters() {
    std::lock_guard lock(counters_mutex);
    counters.samples_received = samples_received;
    counters.samples_ignored = samples_ignored;
    counters.peer_calibrations_received = peer_calibrations_received;
    counters.peer_calibrations_refused = peer_calibrations_refused;
    counters.skeleton_write_failures = write_failures;
    counters.queue_high_water = high_water;
    counters.hub_samples_received = hub_received.load(std::memory_order_relaxed);
    counters.hub_samples_rejected = hub_rejected.load(std::memory_order_relaxed);
    for (const auto& [id, s] : subjects) {
      auto& c = counters.subjects[id];
      c.samples = s.fusion.samples();
      c.rejected = s.fusion.rejected();
      c.frames = s.frames_written;
      c.frames_incomplete = s.fusion.frames_incomplete();
      c.calibrations = s.published_calibration_sequence;
      c.calibrations_adopted = s.adopted_count;
      c.calibration_source_id = s.in_force ? s.in_force->source_id : 0;
      c.calibration_stamp_ns = s.in_force ? s.in_force->stamp_ns : 0;
      c.calibrated = s.fusion.calibration().has_value();
      c.state = to_message(s.fusion.state());
    }
  }

  /// Hub topic, middleware thread: every element into the per-sensor queue under one lock, so
  /// that validation, counters and frame assembly are those of per-sensor samples. A malformed
  /// hub sample is dropped whole and counted.
  void enqueue_hub(const bus::ImuHubSample& h) {
    hub_received.fetch_add(1, std::memory_order_relaxed);
    const bool malformed = h.samples.size() > bus::kMaxHubSamples ||
                           std::any_of(h.samples.begin(), h.samples.end(),
                                       [&](const bus::ImuSample& m) { return m.subject_id != h.subject_id; });
    if (malformed) {
      hub_rejected.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const std::int64_t received = clock();
    enqueue_with([&] {
      for (const auto& m : h.samples) samples_in.push_back({m, received});
      auto& sensors = hub_sensors[hub_key(h.subject_id, h.hub_id)];
      const bool same = sensors.size() == h.samples.size() &&
                        std::equal(sensors.begin(), sensors.end(), h.samples.begin(),
                                   [](std::uint32_t id, const bus::ImuSample& m) { return id == m.sensor_id; });
      if (!same) {
        sensors.clear();
        for (const auto& m : h.samples) sensors.push_back(m.sensor_id);
      }
    });
  }

  /// A hub instance's deadline miss / disposal / lost writer is one per-sensor event for each
  /// sensor of its last sample (key.sensor_id carries the hub id on this topic).
  void enqueue_hub_event(const bus::ReaderEvent& e) {
    using K = bus::ReaderEventKind;
    if (e.kind != K::DeadlineMissed && e.kind != K::InstanceNoWriters && e.kind != K::InstanceDisposed) return;
    enqueue_with([&] {
      const auto it = hub_sensors.find(hub_key(e.key.subject_id, e.key.sensor_id));
      if (it == hub_sensors.end()) return;
      for (std::uint32_t sensor : it->second) {
        bus::ReaderEvent per_sensor = e;
        per_sensor.key.sensor_id = sensor;
        events_in.push_back(per_sensor);
      }
    });
  }
  static std::uint64_t hub_key(std::uint32_t subject, std::uint32_t hub) {
    return (static_cast<std::uint64_t>(subject) << 32) | hub;
  }

  bool queues_empty() const {
    return samples_in.empty() && commands_in.empty() && events_in.empty() && calibrations_in.empty();
  }

  /// Runs `push` under the queue lock, then wakes the loop only when the queues were empty:
  /// otherwise it has not gone to sleep yet (it checks them under the lock before waiting) and
  /// takes this input with the rest.
  template <class Push>
  void enqueue_with(Push&& push) {
    bool was_empty;
    {
      std::lock_guard lock(queue_mutex);
      was_empty = queues_empty();
      push();
    }
    if (was_empty) queue_cv.notify_one();
  }
  void enqueue(auto& queue, auto&& item) {
    enqueue_with([&] { queue.push_back(std::forward<decltype(item)>(item)); });
  }
  void enqueue_sample(const bus::ImuSample& m) { enqueue(samples_in, Received{m, clock()}); }

  /// Moves the queued input out; false when stopped.
  bool take_input(bool wait) {
    std::unique_lock lock(queue_mutex);
    if (wait)
      queue_cv.wait_for(lock, std::chrono::nanoseconds(wait_ns(clock())), [&] {
        return stop || !queues_empty();
      });
    if (stop) return false;
    samples.swap(samples_in);
    commands.swap(commands_in);
    calibrations.swap(calibrations_in);
    events.swap(events_in);
    return true;
  }

  /// `always_count`: publish the counters now (spin_once); the loop does it every 10 ms, since
  /// copying every subject's counts per wake-up would cost more than the fusion at 200 subjects.
  void process_input(bool always_count) {
    high_water = std::max<std::uint64_t>(high_water, samples.size());
    const std::int64_t now = clock();
    for (const auto& c : commands) handle_command(c);
    for (const auto& c : calibrations) handle_calibration(c);  // before samples: a restart's first frame is calibrated
    for (const auto& r : samples) handle_sample(r, now);
    for (const auto& e : events) handle_event(e);
    samples.clear();
    commands.clear();
    calibrations.clear();
    events.clear();
    const std::int64_t t = clock();
    sweep(t);
    if (always_count || t - counters_published_ns >= 10'000'000) {
      publish_counters();
      counters_published_ns = t;
    }
  }
};

FusionNode::FusionNode(bus::Participant& participant, BodyModel model, SensorMap sensors, FusionNodeParams params,
                       Clock clock)
    : impl_(std::make_unique<Impl>()), params_(std::move(params)) {
  // Seconds → ns needs a finite positive value; SubjectFusion checks the rest (model, map, rate).
  if (!(params_.status_period_s > 0.0) || !std::isfinite(params_.status_period_s))
    throw std::invalid_argument("fusion node: status period must be > 0 s");
  Impl& I = *impl_;
  I.params = params_;
  I.clock = std::move(clock);
  SubjectFusionParams sp;
  sp.assembler = params_.assembler;
  sp.calibrator = params_.calibrator;
  sp.solver = params_.solver;
  sp.auto_calibrate = params_.auto_calibrate;
  sp.status_period_ns = static_cast<std::int64_t>(params_.status_period_s * 1e9);
  I.fresh_subject.emplace(model, sensors, sp);
  if (!params_.state_dir.empty()) I.load_state();
  if (!(params_.hold_uncalibrated_s >= 0.0) || !std::isfinite(params_.hold_uncalibrated_s))
    throw std::invalid_argument("fusion node: hold_uncalibrated_s must be ≥ 0 s");
  I.hold_uncalibrated_until_ns = I.clock() + static_cast<std::int64_t>(params_.hold_uncalibrated_s * 1e9);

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
  imu.partition = params_.imu_partition;
  imu.on_sample = [&I](const bus::ImuSample& m) { I.enqueue_sample(m); };
  imu.on_event = [&I](const bus::ReaderEvent& e) { I.enqueue(I.events_in, e); };
  I.imu_reader = participant.make_reader<bus::ImuSample>(imu);
  bus::ReaderOptions<bus::ImuHubSample> hub;
  hub.topic_name = params_.imu_hub_topic;
  hub.partition = params_.imu_partition;
  hub.on_sample = [&I](const bus::ImuHubSample& h) { I.enqueue_hub(h); };
  hub.on_event = [&I](const bus::ReaderEvent& e) { I.enqueue_hub_event(e); };
  I.hub_reader = participant.make_reader<bus::ImuHubSample>(hub);
  bus::ReaderOptions<bus::Command> cmd;
  cmd.topic_name = params_.command_topic;
  cmd.on_sample = [&I](const bus::Command& c) { I.enqueue(I.commands_in, c); };
  I.command_reader = participant.make_reader<bus::Command>(cmd);
  if (params_.follow_peer_calibration) {
    bus::ReaderOptions<bus::Calibration> cr;
    cr.topic_name = params_.calibration_topic;
    cr.on_sample = [&I](const bus::Calibration& c) { I.enqueue(I.calibrations_in, c); };
    I.calibration_reader = participant.make_reader<bus::Calibration>(cr);
  }
}

FusionNode::~FusionNode() {
  stop();
  join();
  // Readers first: no callback may run into a node being destroyed.
  impl_->calibration_reader.reset();
  impl_->command_reader.reset();
  impl_->hub_reader.reset();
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

void FusionNode::offer(const bus::ImuSample& sample) { impl_->enqueue_sample(sample); }

FusionCounters FusionNode::counters() const {
  std::lock_guard lock(impl_->counters_mutex);
  return impl_->counters;
}

FusionStageStats FusionNode::stage_stats() const {
  std::lock_guard lock(impl_->stages_mutex);
  return impl_->stages;
}

void FusionNode::spin_once() {
  if (impl_->take_input(false)) impl_->process_input(true);
}

void FusionNode::run() {
  while (impl_->take_input(true)) impl_->process_input(false);
  impl_->publish_counters();
}

}  // namespace twistmocap::nodes
