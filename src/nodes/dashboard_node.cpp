#include "twistmocap/nodes/dashboard_node.hpp"

#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>
#include <variant>
#include <vector>

#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/nodes/dashboard_analysis.hpp"
#include "twistmocap/nodes/dashboard_messages.hpp"
#include "twistmocap/nodes/ros2_bridge.hpp"
#include "twistmocap/nodes/ros2_messages.hpp"
#include "twistmocap/nodes/session.hpp"

namespace twistmocap::nodes {
namespace fg = web::foxglove;

namespace {

template <class T>
std::string_view bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const char*>(v.data()), v.size()};
}

fg::Channel cdr_channel(std::string topic, std::string_view schema_name, const std::string& schema) {
  return {0, std::move(topic), "cdr", std::string(schema_name), schema, "ros2msg"};
}
fg::Channel json_channel(std::string topic, std::string schema_name) {
  // The page knows these payloads (docs/dashboard.md); the schema is the permissive one.
  return {0, std::move(topic), "json", std::move(schema_name), R"({"type":"object"})", "jsonschema"};
}

/// Per sensor: what the dashboard itself sees of the stream (callback thread writes, loop reads).
struct SensorStream {
  std::uint64_t received = 0;
  std::int64_t last_receive_ns = 0;
  std::int64_t last_publish_ns = 0;
  std::uint32_t filter_flags = 0;
  std::array<float, 64> latency_ms{};  // ring of recent receive − publish
  std::size_t latency_n = 0;
  std::deque<std::pair<std::int64_t, std::uint64_t>> history;  // (tick time, received) over ~1 s
};

struct PendingCommand {
  bus::CommandKind kind = bus::CommandKind::None;
  std::uint64_t sequence = 0;
  std::int64_t sent_ns = 0;
  std::uint64_t calibration_before = 0;
};

struct Subject {
  BodyModel body;
  std::uint64_t calibration_sequence = 0;
  bool have_calibration = false;
  std::optional<PendingCommand> pending;
  SubjectAnalysis analysis;
};

using ClientItem = web::ClientMessage;
struct Item {
  std::variant<bus::Skeleton, bus::Status, bus::Calibration, ClientItem> value;
  std::int64_t receive_ns = 0;
};

}  // namespace

struct DashboardNode::Impl {
  bus::Participant& participant;
  web::FoxgloveServer& server;
  DashboardNodeParams params;
  Clock clock;

  fg::ChannelId ch_skeleton = 0, ch_status = 0, ch_calibration = 0, ch_tf = 0, ch_model = 0, ch_sensors = 0,
                ch_rom = 0, ch_gait = 0, ch_session = 0, ch_events = 0;

  std::unique_ptr<bus::Reader<bus::Skeleton>> skeleton_reader;
  std::unique_ptr<bus::Reader<bus::Status>> status_reader;
  std::unique_ptr<bus::Reader<bus::Calibration>> calibration_reader;
  std::unique_ptr<bus::Reader<bus::ImuSample>> imu_reader;
  std::unique_ptr<bus::Writer<bus::Command>> command_writer;

  mutable std::mutex queue_mutex;
  std::condition_variable cv;
  std::vector<Item> inbox;
  bool stopping = false;
  std::thread thread;

  mutable std::mutex stream_mutex;
  std::map<std::pair<std::uint32_t, std::uint32_t>, SensorStream> streams;  // (subject, sensor)

  mutable std::mutex counters_mutex;
  DashboardCounters counters;

  // Loop thread only.
  std::map<std::uint32_t, Subject> subjects;
  std::uint64_t command_sequence = 0;
  std::unique_ptr<RecorderNode> recorder;
  SessionView session;
  bus::ros2::TFMessage tf;
  std::vector<std::byte> buffer;

  Impl(bus::Participant& p, web::FoxgloveServer& s, DashboardNodeParams pr, Clock c)
      : participant(p), server(s), params(std::move(pr)), clock(std::move(c)) {}

  std::int64_t now() const { return clock(); }

  void push(Item item) {
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      inbox.push_back(std::move(item));
      std::lock_guard<std::mutex> l2(counters_mutex);
      counters.queue_high_water = std::max<std::uint64_t>(counters.queue_high_water, inbox.size());
    }
    cv.notify_one();
  }

  void event(DashboardEvent e) {
    e.stamp_ns = now();
    server.publish(ch_events, static_cast<std::uint64_t>(e.stamp_ns), event_json(e));
  }

  Subject& subject(std::uint32_t id) {
    auto it = subjects.find(id);
    if (it != subjects.end()) return it->second;
    Subject& s = subjects[id];
    s.body = params.body;
    publish_model(id, s);
    return s;
  }

  void publish_model(std::uint32_t id, const Subject& s) {
    server.publish(ch_model, static_cast<std::uint64_t>(now()), dashboard_model_json(id, s.body, params.sensors), id);
  }

  // ---- bus → page ------------------------------------------------------------------------
  void count(std::uint64_t DashboardCounters::*field) {
    std::lock_guard<std::mutex> lock(counters_mutex);
    ++(counters.*field);
  }

  void on_skeleton(const bus::Skeleton& k, std::int64_t receive_ns) {
    count(&DashboardCounters::skeletons);
    Subject& s = subject(k.subject_id);
    buffer.clear();
    bus::cdr::encode_into(k, buffer);
    server.publish(ch_skeleton, static_cast<std::uint64_t>(receive_ns), bytes_of(buffer));
    if (params.tf && server.has_subscribers(ch_tf)) {
      const std::string prefix = bus::ros2_frame_prefix(ros2_subject_namespace(params.ros2_namespace_pattern, k.subject_id));
      skeleton_tf(k, prefix, "world", TfScope::AllSegments, tf);
      buffer.clear();
      bus::cdr::encode_into(tf, buffer);
      server.publish(ch_tf, static_cast<std::uint64_t>(receive_ns), bytes_of(buffer));
    }
    s.analysis.add(k, k.calibrated && k.fusion_state != bus::FusionState::Calibrating);
  }

  void on_status(const bus::Status& st, std::int64_t receive_ns) {
    count(&DashboardCounters::statuses);
    Subject& s = subject(st.subject_id);
    buffer.clear();
    bus::cdr::encode_into(st, buffer);
    server.publish(ch_status, static_cast<std::uint64_t>(receive_ns), bytes_of(buffer), st.subject_id);
    if (!s.pending) return;
    const PendingCommand& p = *s.pending;
    const bool calibrate =
        p.kind == bus::CommandKind::StartNPoseCalibration || p.kind == bus::CommandKind::StartTPoseCalibration;
    if ((calibrate && st.fusion_state == bus::FusionState::Calibrating && st.stamp_ns >= p.sent_ns) ||
        (p.kind == bus::CommandKind::RequestStatus && st.stamp_ns >= p.sent_ns)) {
      event({0, "fusion_ack", st.subject_id, std::string(action_name(p.kind)), p.sequence,
             calibrate ? "fusion " + std::to_string(st.source_id) + " is calibrating: hold the pose still"
                       : "fusion " + std::to_string(st.source_id) + " sent its status"});
      s.pending.reset();
    }
  }

  void on_calibration(const bus::Calibration& c, std::int64_t receive_ns) {
    count(&DashboardCounters::calibrations);
    Subject& s = subject(c.subject_id);
    buffer.clear();
    bus::cdr::encode_into(c, buffer);
    server.publish(ch_calibration, static_cast<std::uint64_t>(receive_ns), bytes_of(buffer), c.subject_id);
    const bool is_new = !s.have_calibration || c.sequence_number != s.calibration_sequence;
    s.have_calibration = true;
    s.calibration_sequence = c.sequence_number;
    if (!is_new) return;
    std::size_t ok = 0, failed = 0, mapped = 0;
    for (const auto& seg : c.segments) {
      mapped += seg.status != bus::SegmentCalibrationStatus::NoSensor;
      ok += seg.status == bus::SegmentCalibrationStatus::Calibrated;
      failed += seg.status == bus::SegmentCalibrationStatus::Failed;
    }
    event({0, "calibration", c.subject_id, "", c.sequence_number,
           "calibration " + std::to_string(c.sequence_number) + ": " + std::to_string(ok) + " of " +
               std::to_string(mapped) + " segments calibrated" +
               (failed ? ", " + std::to_string(failed) + " failed" : std::string())});
    if (s.pending && (s.pending->kind == bus::CommandKind::ReZeroHeading || s.pending->kind == bus::CommandKind::ResetCalibration)) {
      event({0, "fusion_ack", c.subject_id, std::string(action_name(s.pending->kind)), s.pending->sequence,
             "fusion " + std::to_string(c.source_id) + " published calibration " + std::to_string(c.sequence_number)});
      s.pending.reset();
    }
  }

  // ---- page → bus ------------------------------------------------------------------------
  void refuse(const ClientItem& m, const std::string& why) {
    count(&DashboardCounters::commands_rejected);
    server.send_status(m.connection, fg::StatusLevel::Error, why);
    event({0, "error", std::nullopt, "", std::nullopt, why});
  }

  void on_client(const ClientItem& m) {
    if (m.topic == "/twistmocap/command") {
      DashboardCommand c;
      try {
        c = parse_dashboard_command(m.payload);
      } catch (const std::exception& e) {
        refuse(m, std::string("command refused: ") + e.what());
        return;
      }
      bus::Command cmd;
      cmd.subject_id = c.subject_id;
      cmd.source_id = params.source_id;
      cmd.sequence_number = ++command_sequence;
      cmd.stamp_ns = now();
      cmd.kind = c.kind;
      cmd.hold_s = c.hold_s;
      if (!command_writer->write(cmd)) {
        refuse(m, "command not sent: the middleware refused the write");
        return;
      }
      count(&DashboardCounters::commands_sent);
      Subject& s = subject(c.subject_id);
      s.pending = PendingCommand{c.kind, cmd.sequence_number, cmd.stamp_ns, s.calibration_sequence};
      event({0, "command_sent", c.subject_id, c.action, cmd.sequence_number,
             "sent " + c.action + " to subject " + std::to_string(c.subject_id) +
                 (command_writer->matched_count() == 0 ? " (no fusion participant matched yet)" : "")});
      return;
    }
    if (m.topic == "/twistmocap/dashboard/control") {
      DashboardControl c;
      try {
        c = parse_dashboard_control(m.payload);
      } catch (const std::exception& e) {
        refuse(m, std::string("control refused: ") + e.what());
        return;
      }
      control(m, c);
      return;
    }
    refuse(m, "unknown client topic '" + m.topic + "' (/twistmocap/command, /twistmocap/dashboard/control)");
  }

  void control(const ClientItem& m, const DashboardControl& c) {
    using A = DashboardControl::Action;
    switch (c.action) {
      case A::StartRecording: start_recording(m, c); break;
      case A::StopRecording: stop_recording(); break;
      case A::ResetRom:
      case A::ResetGait:
        for (auto& [id, s] : subjects) {
          if (c.subject_id && *c.subject_id != id) continue;
          if (c.action == A::ResetRom) s.analysis.reset_rom(now());
          else s.analysis.reset_gait();
        }
        publish_analysis(true, c.action == A::ResetGait);
        break;
    }
  }

  void start_recording(const ClientItem& m, const DashboardControl& c) {
    if (recorder) {
      refuse(m, "already recording to " + session.file + ": stop it first");
      return;
    }
    const std::uint32_t id = c.subject_id.value_or(subjects.empty() ? 1 : subjects.begin()->first);
    Subject& s = subject(id);
    if (c.height_m && std::abs(*c.height_m - s.body.height_m) > 1e-9) {
      // The height scales the model the page draws and the one the file records.
      s.body = make_body_model(*c.height_m, {}, s.body.subject);
      publish_model(id, s);
    }
    RecorderNodeParams p = params.recorder;
    const std::int64_t t = now();
    p.path = recording_path(params.record_dir, id, c.trial, t);
    p.duration_s.reset();
    p.metadata.subject_ids = {id};
    p.metadata.height_m = s.body.height_m;
    p.metadata.trials = c.trial.empty() ? std::vector<std::string>{} : std::vector<std::string>{c.trial};
    p.metadata.notes = c.notes;
    p.metadata.start_time_ns = t;
    p.metadata.body_model_yaml = body_model_yaml(s.body.height_m);
    p.metadata.sensor_map_yaml = sensor_map_yaml(params.sensors);
    try {
      std::filesystem::create_directories(params.record_dir);
      recorder = std::make_unique<RecorderNode>(participant, p, clock);
      recorder->start();
    } catch (const std::exception& e) {
      recorder.reset();
      session.error = std::string("cannot record: ") + e.what();
      refuse(m, session.error);
      publish_session();
      return;
    }
    count(&DashboardCounters::recordings);
    session.recording = true;
    session.file = p.path;
    session.started_ns = t;
    session.messages_written = 0;
    session.subject_id = id;
    session.height_m = s.body.height_m;
    session.trial = c.trial;
    session.notes = c.notes;
    session.error.clear();
    event({0, "recording_started", id, "", std::nullopt, "recording " + p.path});
    publish_session();
  }

  void stop_recording() {
    if (!recorder) {
      publish_session();
      return;
    }
    recorder->stop();
    recorder->join();
    const RecorderCounters rc = recorder->counters();
    TrialEntry t;
    t.trial = session.trial;
    t.file = session.file;
    t.started_ns = session.started_ns;
    t.duration_s = static_cast<double>(now() - session.started_ns) * 1e-9;
    t.messages = rc.messages_written;
    t.error = recorder->error();
    t.complete = t.error.empty();
    recorder.reset();
    session.trials.push_back(t);
    session.recording = false;
    session.messages_written = rc.messages_written;
    session.error = t.error;
    event({0, t.complete ? "recording_stopped" : "error", session.subject_id, "", std::nullopt,
           t.complete ? "recorded " + std::to_string(t.messages) + " messages to " + t.file
                      : "recording " + t.file + " failed: " + t.error});
    publish_session();
  }

  // ---- periodic ----------------------------------------------------------------------------
  void publish_session() {
    if (recorder) {
      session.messages_written = recorder->counters().messages_written;
      if (const std::string e = recorder->error(); !e.empty()) session.error = e;
    }
    session.record_dir = params.record_dir;
    server.publish(ch_session, static_cast<std::uint64_t>(now()), session_json(session), 0);
  }

  void publish_sensors() {
    const std::int64_t t = now();
    std::map<std::uint32_t, SubjectSensorsView> by_subject;
    {
      std::lock_guard<std::mutex> lock(stream_mutex);
      for (auto& [key, s] : streams) {
        SensorStreamView v;
        v.sensor_id = key.second;
        if (const auto seg = params.sensors.segment_of(key.second)) v.segment = std::string(name(*seg));
        s.history.emplace_back(t, s.received);
        while (s.history.size() > 2 && s.history.front().first < t - 1'000'000'000) s.history.pop_front();
        const auto& [t0, n0] = s.history.front();
        v.rate_hz = t > t0 ? static_cast<double>(s.received - n0) * 1e9 / static_cast<double>(t - t0) : 0.0;
        const std::size_t n = std::min(s.latency_n, s.latency_ms.size());
        if (n > 0) {
          std::array<float, 64> sorted = s.latency_ms;
          std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.begin() + n);
          v.latency_ms_p50 = sorted[n / 2];
          v.latency_ms_max = *std::max_element(s.latency_ms.begin(), s.latency_ms.begin() + n);
        }
        v.received = s.received;
        v.last_publish_stamp_ns = s.last_publish_ns;
        v.silent_ms = static_cast<double>(t - s.last_receive_ns) * 1e-6;
        v.filter_flags = s.filter_flags;
        auto& sub = by_subject[key.first];
        sub.subject_id = key.first;
        sub.sensors.push_back(std::move(v));
      }
    }
    std::vector<SubjectSensorsView> list;
    for (auto& [id, v] : by_subject) list.push_back(std::move(v));
    server.publish(ch_sensors, static_cast<std::uint64_t>(t), sensors_json(t, list));
  }

  void publish_analysis(bool rom, bool gait) {
    const std::int64_t t = now();
    std::vector<std::pair<std::uint32_t, const SubjectAnalysis*>> list;
    for (const auto& [id, s] : subjects) list.emplace_back(id, &s.analysis);
    if (rom) server.publish(ch_rom, static_cast<std::uint64_t>(t), rom_json(list), 0);
    if (gait) server.publish(ch_gait, static_cast<std::uint64_t>(t), gait_json(list), 0);
  }

  void check_acks() {
    const std::int64_t t = now();
    for (auto& [id, s] : subjects) {
      if (!s.pending) continue;
      if (t - s.pending->sent_ns < static_cast<std::int64_t>(params.ack_timeout_s * 1e9)) continue;
      event({0, "error", id, std::string(action_name(s.pending->kind)), s.pending->sequence,
             "no fusion acknowledged " + std::string(action_name(s.pending->kind)) + " for subject " + std::to_string(id) +
                 " within " + std::to_string(static_cast<int>(params.ack_timeout_s)) + " s (is a fusion running for it?)"});
      s.pending.reset();
    }
  }

  void loop() {
    using std::chrono::nanoseconds;
    const std::int64_t start = now();
    const auto period = [](double s) { return static_cast<std::int64_t>(s * 1e9); };
    std::int64_t next_sensors = start, next_rom = start, next_gait = start, next_session = start;
    publish_session();
    std::vector<Item> items;
    while (true) {
      {
        std::unique_lock<std::mutex> lock(queue_mutex);
        const std::int64_t t = now();
        const std::int64_t next = std::min({next_sensors, next_rom, next_gait, next_session});
        if (inbox.empty() && !stopping && next > t)
          cv.wait_for(lock, nanoseconds(std::min<std::int64_t>(next - t, 50'000'000)));
        if (stopping) break;
        items.swap(inbox);
      }
      for (const Item& it : items) {
        std::visit(
            [&](const auto& v) {
              using V = std::decay_t<decltype(v)>;
              if constexpr (std::is_same_v<V, bus::Skeleton>) on_skeleton(v, it.receive_ns);
              else if constexpr (std::is_same_v<V, bus::Status>) on_status(v, it.receive_ns);
              else if constexpr (std::is_same_v<V, bus::Calibration>) on_calibration(v, it.receive_ns);
              else on_client(v);
            },
            it.value);
      }
      items.clear();
      const std::int64_t t = now();
      if (t >= next_sensors) { publish_sensors(); next_sensors = t + period(params.sensors_period_s); }
      if (t >= next_rom || t >= next_gait) {
        const bool rom = t >= next_rom, gait = t >= next_gait;
        publish_analysis(rom, gait);
        if (rom) next_rom = t + period(params.rom_period_s);
        if (gait) next_gait = t + period(params.gait_period_s);
      }
      if (t >= next_session) { publish_session(); check_acks(); next_session = t + period(params.session_period_s); }
      if (params.duration_s && t - start >= period(*params.duration_s)) break;
    }
    stop_recording();
  }
};

DashboardNode::DashboardNode(bus::Participant& participant, web::FoxgloveServer& server, DashboardNodeParams params,
                             Clock clock)
    : impl_(std::make_unique<Impl>(participant, server, std::move(params), std::move(clock))) {
  Impl& I = *impl_;
  if (I.params.source_id == 0) I.params.source_id = static_cast<std::uint32_t>(::getpid());
  // Sequence numbers keep growing across restarts of a dashboard with the same source id, so a
  // fusion that drops repeats never drops a new command.
  I.command_sequence = static_cast<std::uint64_t>(I.now());
  namespace cdr = bus::cdr;
  using D = web::FoxgloveServer::Delivery;
  // Streams a lagging browser may thin out (the next message supersedes); the rest each message.
  I.ch_skeleton = server.add_channel(cdr_channel("/twistmocap/skeleton", cdr::schema_name<bus::Skeleton>(),
                                                 cdr::schema_text<bus::Skeleton>()),
                                     D::Latest);
  I.ch_status = server.add_channel(
      cdr_channel("/twistmocap/status", cdr::schema_name<bus::Status>(), cdr::schema_text<bus::Status>()), D::Latched);
  I.ch_calibration = server.add_channel(cdr_channel("/twistmocap/calibration", cdr::schema_name<bus::Calibration>(),
                                                    cdr::schema_text<bus::Calibration>()),
                                        D::Latched);
  if (I.params.tf)
    I.ch_tf = server.add_channel(cdr_channel("/tf", cdr::schema_name<bus::ros2::TFMessage>(),
                                             cdr::schema_text<bus::ros2::TFMessage>()),
                                 D::Latest);
  I.ch_model = server.add_channel(json_channel("/twistmocap/dashboard/model", "twistmocap.dashboard.Model"), D::Latched);
  I.ch_sensors = server.add_channel(json_channel("/twistmocap/dashboard/sensors", "twistmocap.dashboard.Sensors"), D::Latest);
  I.ch_rom = server.add_channel(json_channel("/twistmocap/dashboard/rom", "twistmocap.dashboard.RangeOfMotion"), D::Latched);
  I.ch_gait = server.add_channel(json_channel("/twistmocap/dashboard/gait", "twistmocap.dashboard.Gait"), D::Latched);
  I.ch_session = server.add_channel(json_channel("/twistmocap/dashboard/session", "twistmocap.dashboard.Session"), D::Latched);
  I.ch_events = server.add_channel(json_channel("/twistmocap/dashboard/events", "twistmocap.dashboard.Event"));
  I.session.record_dir = I.params.record_dir;

  bus::ReaderOptions<bus::Skeleton> ks;
  ks.qos = bus::QosProfile::SkeletonReliable;  // every frame for the curves; keep last 40
  ks.on_sample = [&I](const bus::Skeleton& k) { I.push({k, I.now()}); };
  I.skeleton_reader = participant.make_reader<bus::Skeleton>(ks);
  bus::ReaderOptions<bus::Status> ss;
  ss.qos = bus::QosProfile::StatusLatched;
  ss.on_sample = [&I](const bus::Status& s) { I.push({s, I.now()}); };
  I.status_reader = participant.make_reader<bus::Status>(ss);
  bus::ReaderOptions<bus::Calibration> cs;
  cs.qos = bus::QosProfile::CalibrationLatched;
  cs.on_sample = [&I](const bus::Calibration& c) { I.push({c, I.now()}); };
  I.calibration_reader = participant.make_reader<bus::Calibration>(cs);
  bus::ReaderOptions<bus::ImuSample> is;
  is.qos = bus::QosProfile::ImuStreamReader;
  is.on_sample = [&I](const bus::ImuSample& m) {
    const std::int64_t t = I.now();
    std::lock_guard<std::mutex> lock(I.stream_mutex);
    SensorStream& s = I.streams[{m.subject_id, m.sensor_id}];
    ++s.received;
    s.last_receive_ns = t;
    s.last_publish_ns = m.publish_stamp_ns;
    s.filter_flags = m.filter_flags;
    s.latency_ms[s.latency_n++ % s.latency_ms.size()] = static_cast<float>(static_cast<double>(stamp_difference(t, m.publish_stamp_ns)) * 1e-6);
  };
  I.imu_reader = participant.make_reader<bus::ImuSample>(is);
  I.command_writer = participant.make_writer<bus::Command>();
  server.on_client_message([&I](const web::ClientMessage& m) { I.push({m, I.now()}); });
}

DashboardNode::~DashboardNode() {
  stop();
  join();
  impl_->server.on_client_message(nullptr);
}

void DashboardNode::run() { impl_->loop(); }

void DashboardNode::start() {
  if (!impl_->thread.joinable()) impl_->thread = std::thread([this] { impl_->loop(); });
}

void DashboardNode::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->queue_mutex);
    impl_->stopping = true;
  }
  impl_->cv.notify_all();
}

void DashboardNode::join() {
  if (impl_->thread.joinable()) impl_->thread.join();
}

DashboardCounters DashboardNode::counters() const {
  DashboardCounters c;
  {
    std::lock_guard<std::mutex> lock(impl_->counters_mutex);
    c = impl_->counters;
  }
  std::lock_guard<std::mutex> lock(impl_->stream_mutex);
  c.imu_samples = 0;
  for (const auto& [k, s] : impl_->streams) c.imu_samples += s.received;
  return c;
}

}  // namespace twistmocap::nodes
