// The echo node: queue from the callbacks, statistics and drawing on run()'s thread.

#include "twistmocap/nodes/echo_node.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/skeleton_csv.hpp"
#include "twistmocap/nodes/skeleton_messages.hpp"

namespace twistmocap::nodes {

const char* to_string(bus::FusionState s) {
  switch (s) {
    case bus::FusionState::WaitingForSensors: return "waiting-for-sensors";
    case bus::FusionState::Calibrating: return "calibrating";
    case bus::FusionState::Tracking: return "tracking";
    case bus::FusionState::Degraded: return "degraded";
    case bus::FusionState::Uncalibrated: return "uncalibrated";
  }
  return "?";
}

namespace {

constexpr io::SkeletonCsvColumns kRecordColumns{.stream = true, .twist = true};

}  // namespace

struct EchoNode::Impl {
  EchoNodeParams params;
  std::ostream& out;
  Clock clock;
  std::unique_ptr<std::ofstream> csv;
  std::unique_ptr<bus::Reader<bus::Skeleton>> skeleton_reader;
  std::unique_ptr<bus::Reader<bus::Status>> status_reader;
  std::unique_ptr<bus::Reader<bus::Calibration>> calibration_reader;

  std::mutex queue_mutex;
  std::condition_variable cv;
  struct Received {
    bus::Skeleton skeleton;
    std::int64_t receive_ns;
  };
  std::vector<Received> skeletons_in;
  std::vector<bus::Status> status_in;
  std::vector<bus::Calibration> calibration_in;
  bool stop = false;

  mutable std::mutex summary_mutex;
  EchoSummary summary;
  std::int64_t start_ns = 0;
  std::size_t lines_drawn = 0;

  Impl(EchoNodeParams p, std::ostream& o, Clock c) : params(std::move(p)), out(o), clock(std::move(c)) {}

  bool wanted(std::uint32_t subject) const {
    return params.subjects.empty() ||
           std::find(params.subjects.begin(), params.subjects.end(), subject) != params.subjects.end();
  }

  static std::string angle(const bus::JointState& j, double v) {
    if (!j.isb_valid) return "   --";
    char b[16];
    std::snprintf(b, sizeof b, "%5.1f", v);
    return b;
  }

  std::vector<std::string> subject_lines(const EchoSubjectSummary& s, std::int64_t now) const {
    std::vector<std::string> lines;
    char b[512];
    const auto& lat = s.stream.window_latency().count() ? s.stream.window_latency() : s.stream.latency();
    const char* state = s.last_skeleton ? to_string(s.last_skeleton->fusion_state) : "?";
    std::snprintf(b, sizeof b, "subject %u  %-19s %5.1f Hz  latency p50 %.3f ms p99 %.3f ms  frames %llu  missing %llu",
                  s.subject_id, state, s.stream.recent_rate_hz(now), lat.percentile(0.5) * 1e-6,
                  lat.percentile(0.99) * 1e-6, static_cast<unsigned long long>(s.stream.frames()),
                  static_cast<unsigned long long>(s.stream.missing()));
    lines.emplace_back(b);
    if (s.last_skeleton) {
      const auto& J = s.last_skeleton->joints;
      auto j = [&](JointId id) -> const bus::JointState& { return J[index(id)]; };
      std::snprintf(b, sizeof b,
                    "  ISB deg  knee flex L %s R %s | hip flex L %s R %s | elbow flex L %s R %s | shoulder elev L %s R %s",
                    angle(j(JointId::LeftKnee), j(JointId::LeftKnee).isb_first_deg).c_str(),
                    angle(j(JointId::RightKnee), j(JointId::RightKnee).isb_first_deg).c_str(),
                    angle(j(JointId::LeftHip), j(JointId::LeftHip).isb_first_deg).c_str(),
                    angle(j(JointId::RightHip), j(JointId::RightHip).isb_first_deg).c_str(),
                    angle(j(JointId::LeftElbow), j(JointId::LeftElbow).isb_first_deg).c_str(),
                    angle(j(JointId::RightElbow), j(JointId::RightElbow).isb_first_deg).c_str(),
                    angle(j(JointId::LeftShoulder), j(JointId::LeftShoulder).isb_second_deg).c_str(),
                    angle(j(JointId::RightShoulder), j(JointId::RightShoulder).isb_second_deg).c_str());
      lines.emplace_back(b);
    }
    if (s.last_status) {
      std::size_t present = 0, ok = 0;
      std::uint64_t rejected = s.last_status->rejected_unknown_sensor, deadline = 0;
      std::string stale;
      for (std::size_t k = 0; k < s.last_status->sensors.size(); ++k) {
        const auto& h = s.last_status->sensors[k];
        if (!h.present) continue;
        ++present;
        rejected += h.received - h.accepted;
        deadline += h.deadline_missed;
        if (!h.stale && h.alive) ++ok;
        else {
          stale += ' ';
          stale += name(static_cast<SegmentId>(k));
          stale += '(';
          stale += std::to_string(h.sensor_id);
          stale += ')';
        }
      }
      std::snprintf(b, sizeof b, "  sensors %zu/%zu ok  deadline missed %llu  rejected samples %llu%s%s", ok, present,
                    static_cast<unsigned long long>(deadline), static_cast<unsigned long long>(rejected),
                    stale.empty() ? "" : "  stale/lost:", stale.c_str());
      lines.emplace_back(b);
    }
    return lines;
  }

  void draw(std::int64_t now) {
    std::vector<std::string> lines;
    {
      std::lock_guard lock(summary_mutex);
      for (auto& [id, s] : summary.subjects) {
        auto l = subject_lines(s, now);
        lines.insert(lines.end(), l.begin(), l.end());
        s.stream.reset_window();
      }
    }
    if (params.ansi) {
      std::string frame = "\x1b[H\x1b[J";
      char b[128];
      std::snprintf(b, sizeof b, "twistmocap echo — %.1f s, %llu skeletons\n", (now - start_ns) * 1e-9,
                    static_cast<unsigned long long>(summary.skeletons));
      frame += b;
      if (lines.empty()) frame += "waiting for skeletons…\n";
      for (const auto& l : lines) frame += l + "\x1b[K\n";
      out << frame << std::flush;
    } else {
      for (const auto& l : lines) out << l << '\n';
      out << std::flush;
    }
  }
};

EchoNode::EchoNode(bus::Participant& participant, EchoNodeParams params, std::ostream& out, Clock clock)
    : impl_(std::make_unique<Impl>(std::move(params), out, std::move(clock))) {
  Impl& I = *impl_;
  if (!I.params.record_csv.empty()) {
    I.csv = std::make_unique<std::ofstream>(I.params.record_csv);
    if (!*I.csv) throw io::InputError(I.params.record_csv, "cannot create the CSV file");
    *I.csv << io::skeleton_csv_header(kRecordColumns) << '\n';
  }
  bus::ReaderOptions<bus::Skeleton> sk;
  sk.qos = I.params.reliable ? bus::QosProfile::SkeletonReliable : bus::QosProfile::SkeletonBestEffort;
  sk.topic_name = I.params.skeleton_topic;
  sk.on_sample = [&I](const bus::Skeleton& s) {
    const std::int64_t now = I.clock();
    {
      std::lock_guard lock(I.queue_mutex);
      I.skeletons_in.push_back({s, now});
    }
    I.cv.notify_one();
  };
  bus::ReaderOptions<bus::Status> st;
  st.topic_name = I.params.status_topic;
  st.on_sample = [&I](const bus::Status& s) {
    {
      std::lock_guard lock(I.queue_mutex);
      I.status_in.push_back(s);
    }
    I.cv.notify_one();
  };
  bus::ReaderOptions<bus::Calibration> cal;
  cal.topic_name = I.params.calibration_topic;
  cal.on_sample = [&I](const bus::Calibration& c) {
    {
      std::lock_guard lock(I.queue_mutex);
      I.calibration_in.push_back(c);
    }
    I.cv.notify_one();
  };
  I.status_reader = participant.make_reader<bus::Status>(st);
  I.calibration_reader = participant.make_reader<bus::Calibration>(cal);
  I.skeleton_reader = participant.make_reader<bus::Skeleton>(sk);
}

EchoNode::~EchoNode() {
  stop();
  join();
  impl_->skeleton_reader.reset();
  impl_->calibration_reader.reset();
  impl_->status_reader.reset();
}

void EchoNode::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void EchoNode::stop() {
  {
    std::lock_guard lock(impl_->queue_mutex);
    impl_->stop = true;
  }
  impl_->cv.notify_all();
}

void EchoNode::join() {
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

EchoSummary EchoNode::summary() const {
  std::lock_guard lock(impl_->summary_mutex);
  return impl_->summary;
}

EchoSummary EchoNode::run() {
  Impl& I = *impl_;
  I.start_ns = I.clock();
  const auto refresh_ns = static_cast<std::int64_t>(1e9 / (I.params.refresh_hz > 0 ? I.params.refresh_hz : 4.0));
  const auto draw_period_ns = I.params.ansi ? refresh_ns : static_cast<std::int64_t>(I.params.plain_period_s * 1e9);
  std::int64_t next_draw = I.start_ns + draw_period_ns;
  const bool has_end = I.params.duration_s.has_value();
  const std::int64_t end_ns = has_end ? I.start_ns + static_cast<std::int64_t>(*I.params.duration_s * 1e9) : 0;
  std::vector<Impl::Received> skeletons;
  std::vector<bus::Status> statuses;
  std::vector<bus::Calibration> calibrations;
  std::string line;  // one CSV row, reused
  bool done = false;
  while (!done) {
    {
      std::unique_lock lock(I.queue_mutex);
      std::int64_t wake = next_draw;
      if (has_end) wake = std::min(wake, end_ns);
      const std::int64_t wait = std::max<std::int64_t>(wake - I.clock(), 0);
      I.cv.wait_for(lock, std::chrono::nanoseconds(wait), [&] {
        return I.stop || !I.skeletons_in.empty() || !I.status_in.empty() || !I.calibration_in.empty();
      });
      if (I.stop) done = true;
      skeletons.swap(I.skeletons_in);
      statuses.swap(I.status_in);
      calibrations.swap(I.calibration_in);
    }
    {
      std::lock_guard lock(I.summary_mutex);
      for (const auto& c : calibrations) {
        if (!I.wanted(c.subject_id)) continue;
        auto& s = I.summary.subjects[c.subject_id];
        s.subject_id = c.subject_id;
        s.last_calibration = c;
        ++s.calibrations;
      }
      for (const auto& st : statuses) {
        if (!I.wanted(st.subject_id)) continue;
        auto& s = I.summary.subjects[st.subject_id];
        s.subject_id = st.subject_id;
        s.last_status = st;
      }
      for (const auto& r : skeletons) {
        if (!I.wanted(r.skeleton.subject_id)) continue;
        if (I.params.count && I.summary.skeletons >= *I.params.count) break;
        auto& s = I.summary.subjects[r.skeleton.subject_id];
        s.subject_id = r.skeleton.subject_id;
        const std::optional<std::int64_t> latency =
            r.skeleton.first_sample_publish_stamp_ns > 0
                ? std::optional<std::int64_t>(stamp_difference(r.receive_ns, r.skeleton.first_sample_publish_stamp_ns))
                : std::nullopt;
        s.stream.add(r.skeleton.frame_sequence, r.receive_ns, latency);
        s.last_skeleton = r.skeleton;
        ++I.summary.skeletons;
        if (I.csv) {
          line.clear();
          io::append_skeleton_csv_row(line, skeleton_row(r.skeleton, r.receive_ns), kRecordColumns);
          *I.csv << line;
        }
      }
      if (I.params.count && I.summary.skeletons >= *I.params.count) {
        I.summary.stopped_by_count = true;
        done = true;
      }
    }
    skeletons.clear();
    statuses.clear();
    calibrations.clear();
    const std::int64_t now = I.clock();
    if (has_end && now >= end_ns) done = true;
    if (I.params.live_view && now >= next_draw) {
      I.draw(now);
      next_draw = now + draw_period_ns;
    }
  }
  if (I.csv) I.csv->flush();
  std::lock_guard lock(I.summary_mutex);
  I.summary.elapsed_s = (I.clock() - I.start_ns) * 1e-9;
  return I.summary;
}

void print_summary(std::ostream& out, const EchoSummary& summary) {
  char b[512];
  std::snprintf(b, sizeof b, "echo summary: %llu skeletons in %.1f s from %zu subject(s)\n",
                static_cast<unsigned long long>(summary.skeletons), summary.elapsed_s, summary.subjects.size());
  out << b;
  for (const auto& [id, s] : summary.subjects) {
    const auto& L = s.stream.latency();
    std::snprintf(b, sizeof b,
                  "  subject %u: frames %llu, rate %.2f Hz, latency p50 %.3f ms p99 %.3f ms max %.3f ms, "
                  "gaps %llu (%llu frames missing), state %s, calibrations %llu\n",
                  id, static_cast<unsigned long long>(s.stream.frames()), s.stream.rate_hz(), L.percentile(0.5) * 1e-6,
                  L.percentile(0.99) * 1e-6, L.max() * 1e-6, static_cast<unsigned long long>(s.stream.gaps()),
                  static_cast<unsigned long long>(s.stream.missing()),
                  s.last_skeleton ? to_string(s.last_skeleton->fusion_state) : "?",
                  static_cast<unsigned long long>(s.calibrations));
    out << b;
  }
}

}  // namespace twistmocap::nodes
