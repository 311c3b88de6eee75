// twistmocap bench: end-to-end latency and throughput of the distributed pipeline, next to
// the bare DDS round-trip floor measured in the same run (a benchmark, not a test).
//
//   load generator process ──ImuSample──► fusion process ──Skeleton──► this process
//   (N subjects × 15 sensors at 40 Hz)     (twistmocap fusion)          (latency, gaps)
//
// Latency of a frame = arrival here − publish stamp of the first IMU sample of that frame
// (Skeleton::first_sample_publish_stamp_ns), and − that of the sample that completed it
// (completing_sample_publish_stamp_ns): every process is on this host's CLOCK_REALTIME. Stages
// of the completing sample's path: its DDS hop into the fusion, the fusion's queue, solve and
// write (the fusion's own stamps, `twistmocap fusion --stage-stats`), and the skeleton's DDS hop
// to this reader (arrival − fusion_publish_stamp_ns).
// The floor: ping-pong of an ImuSample between this process and a `bench-pong` process on
// the same vendor, best effort, through the same bus layer (enqueue → own thread → write),
// reported as round trip and as one way (half).

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bus_cli_options.hpp"
#include "child_process.hpp"
#include "cli_enums.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/sim/imu_synthesis.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/imu_node.hpp"
#include "twistmocap/nodes/stream_stats.hpp"

namespace twistmocap::cli {
namespace {

using namespace std::chrono_literals;
constexpr const char* kPingTopic = "twistmocap/bench/ping";
constexpr const char* kPongTopic = "twistmocap/bench/pong";
constexpr std::int64_t kFramePeriodNs = 25'000'000;  // 40 Hz

std::int64_t now_ns() { return nodes::realtime_ns(); }

bus::BusOptions local_options(bus::Vendor v, int domain, const std::string& name) {
  bus::BusOptions o;
  o.vendor = v;
  o.domain_id = domain;
  o.discovery = bus::Discovery::Localhost;
  o.name = name;
  return o;
}

/// The hidden helper commands' options (bench-load, bench-pong).
struct HelperOptions {
  std::optional<bus::Vendor> vendor;
  int domain = 0;
  int subjects = 1;
  double duration_s = 10;
  bool hub = false;  ///< bench-load: one ImuHubSample per subject and tick instead of 15 ImuSample
};

// ---- bench-pong: echoes every ping back, from its own thread --------------------------------
int run_pong(const HelperOptions& o) {
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); });
  auto p = bus::make_participant(local_options(*o.vendor, o.domain, "twistmocap-bench-pong"));
  std::vector<bus::ImuSample> inbox;
  auto writer = p->make_writer<bus::ImuSample>({.qos = {}, .ownership_strength = 0, .topic_name = kPongTopic});
  bus::ReaderOptions<bus::ImuSample> ro;
  ro.topic_name = kPingTopic;
  ro.on_sample = [&](const bus::ImuSample& s) { wake.update([&] { inbox.push_back(s); }); };
  auto reader = p->make_reader<bus::ImuSample>(ro);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration_s);
  std::vector<bus::ImuSample> batch;
  while (!wake.stop_requested() && std::chrono::steady_clock::now() < end) {
    wake.wait_until(end, [&] { return !inbox.empty(); });
    wake.update([&] { batch.swap(inbox); });
    for (const auto& s : batch) writer->write(s);
    batch.clear();
  }
  return 0;
}

struct FloorResult {
  std::string vendor;  ///< "fastdds", or "fastdds↔cyclone" (ping ↔ pong vendor)
  bus::Vendor ping = bus::Vendor::FastDds, pong = bus::Vendor::FastDds;
  std::size_t sent = 0, received = 0;
  nodes::LatencyStats rtt;
};

/// Ping from this process on `vendor`, pong in a child on `pong_vendor`: the two hops of a
/// run whose IMU (and reader) use `vendor` and whose fusion uses `pong_vendor`.
FloorResult measure_floor(bus::Vendor vendor, bus::Vendor pong_vendor, int domain, int samples, const Wakeup& wake) {
  FloorResult r;
  r.ping = vendor;
  r.pong = pong_vendor;
  r.vendor = vendor == pong_vendor ? std::string(bus::name(vendor))
                                   : fmt::format("{}↔{}", bus::name(vendor), bus::name(pong_vendor));
  ChildProcess pong({self_executable(), "bench-pong", "--dds", std::string(bus::name(pong_vendor)), "--domain",
                     std::to_string(domain), "--duration", "60"},
                    {ChildProcess::Output::Null, {}, {}});
  auto p = bus::make_participant(local_options(vendor, domain, "twistmocap-bench-ping"));
  std::mutex m;
  std::condition_variable cv;
  std::size_t got = 0;
  bus::ReaderOptions<bus::ImuSample> ro;
  ro.topic_name = kPongTopic;
  ro.on_sample = [&](const bus::ImuSample& s) {
    const std::int64_t now = now_ns();
    std::lock_guard lk(m);
    r.rtt.add(now - s.publish_stamp_ns);
    ++got;
    cv.notify_all();
  };
  auto reader = p->make_reader<bus::ImuSample>(ro);
  auto writer = p->make_writer<bus::ImuSample>({.qos = {}, .ownership_strength = 0, .topic_name = kPingTopic});
  if (!writer->wait_for_matched(1, 10s) || !reader->wait_for_matched(1, 10s)) return r;
  // Warm-up until the first echo comes back (a match does not prove data flows): best effort,
  // so a ping that found no reader yet is resent after 50 ms.
  bus::ImuSample s;
  s.subject_id = 999;
  s.sensor_id = 1;
  for (int i = 0; i < 200 && !wake.stop_requested(); ++i) {
    s.publish_stamp_ns = now_ns();
    writer->write(s);
    std::unique_lock lk(m);
    if (cv.wait_for(lk, 50ms, [&] { return got > 0; })) break;
  }
  {
    std::lock_guard lk(m);
    r.rtt.clear();
    got = 0;
  }
  for (int i = 0; i < samples && !wake.stop_requested(); ++i) {
    s.sequence_number = static_cast<std::uint64_t>(i);
    s.publish_stamp_ns = now_ns();
    writer->write(s);
    ++r.sent;
    std::unique_lock lk(m);
    cv.wait_for(lk, 20ms, [&] { return got >= r.sent; });  // one in flight at a time; a lost one times out
  }
  std::unique_lock lk(m);
  cv.wait_for(lk, 200ms, [&] { return got >= r.sent; });  // the last echo, unless it was lost
  r.received = got;
  return r;
}

// ---- bench-load: N subjects × 15 sensors of true quaternions at 40 Hz ------------------------
int run_load(const HelperOptions& o) {
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); });
  auto p = bus::make_participant(local_options(*o.vendor, o.domain, "twistmocap-bench-load"));
  // One writer per subject, as one IMU node per subject has: a writer's instances are its
  // subject's 15 sensors (Fast DDS 2.9 scans a writer's instances for the next deadline on every
  // write, so one writer for all subjects would measure that scan, not a deployment).
  std::vector<std::unique_ptr<bus::Writer<bus::ImuSample>>> writers;
  std::vector<std::unique_ptr<bus::Writer<bus::ImuHubSample>>> hub_writers;
  for (int subj = 1; subj <= o.subjects; ++subj) {
    if (o.hub) hub_writers.push_back(p->make_writer<bus::ImuHubSample>());
    else writers.push_back(p->make_writer<bus::ImuSample>());
  }
  // Precompute one subject's 40 Hz quaternions (noise-free: the load is what is measured).
  const BodyModel model = make_body_model(1.75);
  const auto motion = make_builtin_motion("upper_limb");
  const auto mounts = make_mounts(model, default_sensor_map(), Placement::Tidy);
  ImuSimParams sp;
  sp.rate_hz = 40.0;
  ImuSimulator sim(model, *motion, mounts, sp);
  const ImuRecording rec = sim.run();
  const std::size_t frames = rec.sensors.front().t_ns.size();
  for (auto& w : writers) w->wait_for_matched(1, 10s);
  for (auto& w : hub_writers) w->wait_for_matched(1, 10s);
  bus::ImuHubSample hub;
  hub.hub_id = 1;
  hub.samples.resize(rec.sensors.size());
  std::int64_t tick = (now_ns() / kFramePeriodNs + 2) * kFramePeriodNs;
  const std::int64_t first_tick = tick;
  const std::int64_t end = tick + static_cast<std::int64_t>(o.duration_s * 1e9);
  std::uint64_t k = 0;
  bus::ImuSample s;
  while (!wake.stop_requested() && tick < end) {
    // Pacing (the real-time rate), not synchronisation; a stop ends the wait.
    wake.wait_for(std::chrono::nanoseconds(std::max<std::int64_t>(0, tick - now_ns())), [] { return false; });
    const std::size_t f = k % frames;
    for (int subj = 1; subj <= o.subjects; ++subj) {
      if (o.hub) hub.publish_stamp_ns = now_ns();
      for (std::size_t i = 0; i < rec.sensors.size(); ++i) {
        const auto& sr = rec.sensors[i];
        const Eigen::Quaterniond& q = sr.earth_R_sensor[f];
        s.subject_id = static_cast<std::uint32_t>(subj);
        s.sensor_id = sr.mount.sensor;
        s.sequence_number = k;
        s.sensor_stamp_ns = tick;
        s.earth_R_sensor = {q.w(), q.x(), q.y(), q.z()};
        if (o.hub) {
          s.publish_stamp_ns = hub.publish_stamp_ns;
          hub.samples[i] = s;
        } else {
          s.publish_stamp_ns = now_ns();
          writers[static_cast<std::size_t>(subj - 1)]->write(s);
        }
      }
      if (o.hub) {
        hub.subject_id = static_cast<std::uint32_t>(subj);
        hub.sequence_number = k;
        hub_writers[static_cast<std::size_t>(subj - 1)]->write(hub);
      }
    }
    ++k;
    tick += kFramePeriodNs;
  }
  // What the load really achieved: with too little CPU the ticks run late, and the input rate
  // (not the fusion) is what limits the skeleton rate. The bench reads this line from the log.
  const double span_s = static_cast<double>(now_ns() - first_tick) * 1e-9;
  const auto written = k * static_cast<std::uint64_t>(o.subjects) * rec.sensors.size();
  fmt::print("load: {} samples in {:.3f} s = {:.0f} samples/s\n", written, span_s,
             static_cast<double>(written) / span_s);
  return 0;
}

// ---- the end-to-end run ------------------------------------------------------------------------
struct ProcUsage {
  double cpu_s = 0;
  double peak_rss_mb = 0;
};

ProcUsage proc_usage(int pid) {
  ProcUsage u;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (std::getline(stat, line)) {
    // Fields after the ")" of the command name: state is field 3; utime 14, stime 15.
    const auto rp = line.rfind(')');
    std::istringstream is(line.substr(rp + 2));
    std::vector<std::string> f;
    for (std::string x; is >> x;) f.push_back(x);
    if (f.size() > 13) {
      const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
      u.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / hz;
    }
  }
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) u.peak_rss_mb = std::stod(line.substr(6)) / 1024.0;
  return u;
}

/// One stage's figures [µs], as the fusion's --stage-stats JSON or this reader measured them.
struct StageFigures {
  double p50_us = 0, p99_us = 0, max_us = 0;
  std::uint64_t count = 0;
};
StageFigures figures(const nodes::LatencyStats& l) {
  return {static_cast<double>(l.percentile(0.5)) / 1e3, static_cast<double>(l.percentile(0.99)) / 1e3,
          static_cast<double>(l.max()) / 1e3, l.count()};
}

/// The fusion's stages (receive, queue, solve, write) from its --stage-stats file; empty
/// figures when the file is missing (the run's error says why).
std::map<std::string, StageFigures> read_fusion_stages(const std::string& path) {
  std::map<std::string, StageFigures> out;
  std::ifstream f(path);
  if (!f) return out;
  const auto j = nlohmann::json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return out;
  for (const char* k : {"receive", "queue", "solve", "write"})
    if (j.contains(k) && j[k].is_object())
      out[k] = {j[k].value("p50_us", 0.0), j[k].value("p99_us", 0.0), j[k].value("max_us", 0.0),
                j[k].value("count", std::uint64_t{0})};
  return out;
}

/// How the load publishes: one ImuSample per sensor, or one ImuHubSample per subject and tick.
enum class BenchTopic : std::uint8_t { Sensor, Hub };
constexpr std::array<EnumName<BenchTopic>, 2> kBenchTopicNames{{{"sensor", BenchTopic::Sensor}, {"hub", BenchTopic::Hub}}};
std::string_view name(BenchTopic t) { return t == BenchTopic::Hub ? "hub" : "sensor"; }

struct E2EResult {
  std::string label;
  BenchTopic topic = BenchTopic::Sensor;
  int subjects = 0;
  double duration_s = 0;
  std::uint64_t frames = 0, expected = 0, missing = 0, subjects_seen = 0;
  double rate_per_subject_hz = 0;
  double load_rate = 0;  ///< samples/s the load generator achieved (60 000 wanted at 100 subjects)
  nodes::LatencyStats latency;             ///< from the first sample of the frame
  nodes::LatencyStats latency_completing;  ///< from the sample that completed it
  nodes::LatencyStats skeleton_hop;        ///< fusion write → arrival here
  std::map<std::string, StageFigures> fusion_stages;
  double floor_rtt_p50_us = 0;             ///< of the same vendors, measured in this run
  ProcUsage fusion;
  double fusion_cpu_percent = 0;
  std::string error;
};

/// Which vendor each of the three processes uses.
enum class BenchRun : std::uint8_t { FastDds, Cyclone, Cross, Cross2 };
constexpr std::array<EnumName<BenchRun>, 4> kBenchRunNames{{
    {"fastdds", BenchRun::FastDds},
    {"cyclone", BenchRun::Cyclone},
    {"cross", BenchRun::Cross},
    {"cross2", BenchRun::Cross2},
}};

struct RunVendors {
  bus::Vendor imu, fusion, reader;
};

RunVendors vendors_of(BenchRun run) {
  using V = bus::Vendor;
  switch (run) {
    case BenchRun::FastDds: return {V::FastDds, V::FastDds, V::FastDds};
    case BenchRun::Cyclone: return {V::Cyclone, V::Cyclone, V::Cyclone};
    case BenchRun::Cross: return {V::FastDds, V::Cyclone, V::FastDds};
    case BenchRun::Cross2: return {V::Cyclone, V::FastDds, V::Cyclone};
  }
  return {V::FastDds, V::FastDds, V::FastDds};
}

struct BenchOptions {
  std::vector<int> subjects{1, 10, 100, 200};
  std::vector<BenchRun> runs{BenchRun::FastDds, BenchRun::Cyclone, BenchRun::Cross};
  std::vector<BenchTopic> topics{BenchTopic::Sensor, BenchTopic::Hub};
  double duration_s = 10.0;
  int domain = 210;
  int floor_samples = 2000;
  int startup_repetitions = 5;
  std::string json;
  std::string log_dir = "/tmp";
};

/// The load generator's own count of what it sent ("load: … = R samples/s" in its log).
double load_rate_from_log(const std::string& path) {
  double rate = 0;
  std::ifstream lf(path);
  for (std::string line; std::getline(lf, line);) {
    const auto eq = line.find("= ");
    if (line.rfind("load:", 0) == 0 && eq != std::string::npos) rate = std::stod(line.substr(eq + 2));
  }
  return rate;
}

E2EResult run_e2e(const RunVendors& v, BenchTopic topic, int subjects, int domain, double duration_s,
                  const std::string& log_dir, Wakeup& wake) {
  E2EResult r;
  r.subjects = subjects;
  r.duration_s = duration_s;
  r.topic = topic;
  r.label = fmt::format("{}→{}→{}", bus::name(v.imu), bus::name(v.fusion), bus::name(v.reader));
  const std::string exe = self_executable();
  const std::string d = std::to_string(domain);
  const std::string log = log_dir + "/fusion-" + d + ".log", load_log = log_dir + "/load-" + d + ".log";
  const std::string stages_file = log_dir + "/fusion-stages-" + d + ".json";
  std::remove(stages_file.c_str());
  ChildProcess fusion({exe, "fusion", "--dds", std::string(bus::name(v.fusion)), "--domain", d, "--stage-stats",
                       stages_file},
                      {ChildProcess::Output::File, log, {}});
  auto p = bus::make_participant(local_options(v.reader, domain, "twistmocap-bench-reader"));
  // Written under the Wakeup's lock (the reader's thread), read under it or once the reader is gone.
  std::map<std::uint32_t, nodes::StreamStats> streams;
  nodes::LatencyStats from_completing, skeleton_hop;
  std::map<std::uint32_t, std::int64_t> newest_stamp;  // per subject, measured or not
  std::atomic<std::int64_t> measure_from{std::numeric_limits<std::int64_t>::max()};
  std::atomic<std::int64_t> measure_to{std::numeric_limits<std::int64_t>::max()};
  bus::ReaderOptions<bus::Skeleton> ro;
  ro.qos = bus::QosProfile::SkeletonReliable;
  ro.on_sample = [&](const bus::Skeleton& k) {
    const std::int64_t now = now_ns();
    wake.update([&] {
      auto& newest = newest_stamp[k.subject_id];
      newest = std::max(newest, k.frame_stamp_ns);
      // Steady state only: the warm-up (discovery, first samples) and the frames after the load
      // stops (released by the bounded wait, with held samples) are not measured.
      if (k.frame_stamp_ns < measure_from.load() || k.frame_stamp_ns >= measure_to.load()) return;
      streams[k.subject_id].add(k.frame_sequence, now, now - k.first_sample_publish_stamp_ns);
      from_completing.add(now - k.completing_sample_publish_stamp_ns);
      skeleton_hop.add(now - k.fusion_publish_stamp_ns);
    });
  };
  auto reader = p->make_reader<bus::Skeleton>(ro);
  if (!reader->wait_for_matched(1, 15s)) {
    r.error = "fusion process did not appear (log: " + log + ")";
    return r;
  }
  const double warmup_s = 1.0;
  std::vector<std::string> load_args{exe, "bench-load", "--dds", std::string(bus::name(v.imu)), "--domain", d,
                                     "--subjects", std::to_string(subjects), "--duration",
                                     std::to_string(duration_s + warmup_s)};
  if (topic == BenchTopic::Hub) load_args.push_back("--hub");
  ChildProcess load(load_args, {ChildProcess::Output::File, load_log, {}});
  // Measure frames whose time is ≥ 1 s after the load starts: discovery and first-sample
  // effects stay out; every frame after that counts, so a lost frame shows as a gap.
  const std::int64_t from = (now_ns() / kFramePeriodNs + 2) * kFramePeriodNs +
                            static_cast<std::int64_t>(warmup_s * 1e9) + 50'000'000;
  measure_to = from + static_cast<std::int64_t>(duration_s * 1e9) - 100'000'000;
  measure_from = from;
  const ProcUsage before = proc_usage(fusion.pid());
  const auto t0 = std::chrono::steady_clock::now();
  // Until the load generator has finished (or the fusion process died, or a signal) …
  wake.wait_until(t0 + std::chrono::duration<double>(duration_s + warmup_s + 20.0),
                  [&] { return load.poll().has_value() || fusion.poll().has_value(); });
  // … and every subject's skeletons have passed the measured window (the last ones are in flight).
  wake.wait_for(2s, [&] {
    if (newest_stamp.size() < static_cast<std::size_t>(subjects)) return false;
    return std::all_of(newest_stamp.begin(), newest_stamp.end(),
                       [&](const auto& kv) { return kv.second >= measure_to.load() - kFramePeriodNs; });
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.fusion = proc_usage(fusion.pid());
  r.fusion_cpu_percent = 100.0 * (r.fusion.cpu_s - before.cpu_s) / wall;
  load.stop();
  fusion.stop();
  reader.reset();
  r.latency_completing = from_completing;
  r.skeleton_hop = skeleton_hop;
  r.fusion_stages = read_fusion_stages(stages_file);
  r.load_rate = load_rate_from_log(load_log);
  r.subjects_seen = streams.size();
  double rate_sum = 0;
  for (auto& [id, st] : streams) {
    r.frames += st.frames();
    r.missing += st.missing();
    r.latency.merge(st.latency());
    rate_sum += st.rate_hz();
  }
  r.rate_per_subject_hz = streams.empty() ? 0 : rate_sum / static_cast<double>(streams.size());
  r.expected = static_cast<std::uint64_t>(std::llround((duration_s - 0.1) * 40.0)) * static_cast<std::uint64_t>(subjects);
  // Lost: sequence gaps, or frames of the measured window that never arrived (also at its edges).
  r.missing = std::max(r.missing, r.expected > r.frames ? r.expected - r.frames : 0);
  if (r.subjects_seen < static_cast<std::uint64_t>(subjects))
    r.error = "skeletons of only " + std::to_string(r.subjects_seen) + " subjects received (log: " + log + ")";
  return r;
}

double us(std::int64_t ns) { return static_cast<double>(ns) / 1000.0; }

/// Time to the first skeleton: the fusion and load processes and this reader all start at
/// t0 (discovery included); the first Skeleton's arrival − t0.
struct StartupResult {
  std::string label;
  std::vector<double> first_skeleton_ms;  ///< one per repetition; a missing one is an error
  std::string error;
};

StartupResult measure_startup(const RunVendors& v, int domain, int repetitions, const std::string& log_dir,
                              Wakeup& wake) {
  StartupResult r;
  r.label = fmt::format("{}→{}→{}", bus::name(v.imu), bus::name(v.fusion), bus::name(v.reader));
  const std::string exe = self_executable(), d = std::to_string(domain);
  for (int i = 0; i < repetitions && !wake.stop_requested(); ++i) {
    std::atomic<std::int64_t> first{0};
    const std::int64_t t0 = now_ns();
    ChildProcess fusion({exe, "fusion", "--dds", std::string(bus::name(v.fusion)), "--domain", d},
                        {ChildProcess::Output::File, log_dir + "/startup-fusion-" + d + ".log", {}});
    ChildProcess load({exe, "bench-load", "--dds", std::string(bus::name(v.imu)), "--domain", d, "--subjects", "1",
                       "--duration", "5"},
                      {ChildProcess::Output::File, log_dir + "/startup-load-" + d + ".log", {}});
    auto p = bus::make_participant(local_options(v.reader, domain, "twistmocap-bench-reader"));
    bus::ReaderOptions<bus::Skeleton> ro;
    ro.qos = bus::QosProfile::SkeletonReliable;
    ro.on_sample = [&](const bus::Skeleton&) {
      std::int64_t expected = 0;
      if (first.compare_exchange_strong(expected, now_ns())) wake.notify();
    };
    auto reader = p->make_reader<bus::Skeleton>(ro);
    wake.wait_for(5s, [&] { return first.load() != 0; });
    reader.reset();
    load.stop();
    fusion.stop();
    if (first.load() == 0) {
      r.error = "no skeleton within 5 s";
      break;
    }
    r.first_skeleton_ms.push_back(static_cast<double>(first.load() - t0) / 1e6);
  }
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

nlohmann::ordered_json stage_json(const StageFigures& f) {
  return {{"p50_us", f.p50_us}, {"p99_us", f.p99_us}, {"max_us", f.max_us}, {"count", f.count}};
}

/// The floor of a run: the ping-pong between its IMU/reader vendor and its fusion vendor.
const FloorResult* floor_of(const std::vector<FloorResult>& floors, const RunVendors& v) {
  for (const auto& f : floors)
    if (f.ping == v.imu && f.pong == v.fusion) return &f;
  return nullptr;
}

/// The results as JSON (docs/benchmarks.md), the numbers as the tables print them.
std::string results_json(const std::vector<FloorResult>& floors, const std::vector<E2EResult>& results,
                         const std::vector<StartupResult>& startups) {
  nlohmann::ordered_json floor = nlohmann::ordered_json::array(), e2e = nlohmann::ordered_json::array(),
                         startup = nlohmann::ordered_json::array();
  for (const auto& f : floors)
    floor.push_back({{"vendor", f.vendor},
                     {"samples", f.received},
                     {"rtt_p50_us", us(f.rtt.percentile(0.5))},
                     {"rtt_p99_us", us(f.rtt.percentile(0.99))},
                     {"rtt_max_us", us(f.rtt.max())}});
  for (const auto& r : results) {
    nlohmann::ordered_json stages;
    for (const auto& [name, f] : r.fusion_stages) stages[name] = stage_json(f);
    stages["skeleton_hop"] = stage_json(figures(r.skeleton_hop));
    e2e.push_back({{"run", r.label},
                   {"topic", name(r.topic)},
                   {"subjects", r.subjects},
                   {"frames", r.frames},
                   {"expected", r.expected},
                   {"lost", r.missing},
                   {"rate_per_subject_hz", r.rate_per_subject_hz},
                   {"p50_us", us(r.latency.percentile(0.5))},
                   {"p99_us", us(r.latency.percentile(0.99))},
                   {"max_us", us(r.latency.max())},
                   {"completing_p50_us", us(r.latency_completing.percentile(0.5))},
                   {"completing_p99_us", us(r.latency_completing.percentile(0.99))},
                   {"completing_max_us", us(r.latency_completing.max())},
                   {"floor_rtt_p50_us", r.floor_rtt_p50_us},
                   {"completing_p50_over_floor", r.floor_rtt_p50_us > 0 ? us(r.latency_completing.percentile(0.5)) / r.floor_rtt_p50_us : 0.0},
                   {"stages", stages},
                   {"fusion_cpu_percent", r.fusion_cpu_percent},
                   {"fusion_peak_rss_mb", r.fusion.peak_rss_mb},
                   {"load_samples_per_s", r.load_rate},
                   {"error", r.error}});
  }
  for (const auto& st : startups)
    startup.push_back({{"run", st.label},
                       {"first_skeleton_ms", st.first_skeleton_ms},
                       {"median_ms", median(st.first_skeleton_ms)},
                       {"max_ms", st.first_skeleton_ms.empty() ? 0.0 : *std::max_element(st.first_skeleton_ms.begin(), st.first_skeleton_ms.end())},
                       {"error", st.error}});
  const nlohmann::ordered_json j = {
      {"floor", std::move(floor)}, {"end_to_end", std::move(e2e)}, {"startup", std::move(startup)}};
  return j.dump(2) + "\n";
}

int run_bench(const BenchOptions& o) {
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); }, [&wake] { wake.notify(); });
  // Domains rotate over a small range: each run's processes are gone before the id comes back.
  int next_domain = 0;
  auto domain = [&] { return o.domain + (next_domain++ % 16); };
  fmt::print("DDS round-trip floor: ImuSample ping-pong between two processes, best effort, loopback\n"
             "(the two hops of a run: IMU → fusion and fusion → reader)\n");
  fmt::print("  {:<16} {:>8} {:>10} {:>10} {:>10} {:>12}\n", "ping↔pong", "samples", "rtt p50", "rtt p99", "rtt max",
             "one-way p50");
  std::vector<FloorResult> floors;
  for (const BenchRun run : o.runs) {
    const RunVendors v = vendors_of(run);
    if (wake.stop_requested() || floor_of(floors, v)) continue;
    FloorResult f = measure_floor(v.imu, v.fusion, domain(), o.floor_samples, wake);
    fmt::print("  {:<16} {:8} {:8.1f} µs {:8.1f} µs {:8.1f} µs {:10.1f} µs\n", f.vendor, f.received,
               us(f.rtt.percentile(0.5)), us(f.rtt.percentile(0.99)), us(f.rtt.max()), us(f.rtt.percentile(0.5)) / 2.0);
    std::fflush(stdout);
    floors.push_back(std::move(f));
  }
  fmt::print("\nEnd to end: IMU samples written → skeleton received (3 processes, 15 sensors/subject, 40 Hz)\n");
  fmt::print("  {:<26} {:<6} {:>4} {:>9} {:>9} {:>9} {:>7} {:>6} {:>6} {:>8}\n", "imu→fusion→reader", "topic", "subj",
             "samples/s", "sent/s", "skel/s", "Hz/subj", "lost", "CPU%", "peak MB");
  std::vector<E2EResult> results;
  bool all_ok = true;
  for (const BenchRun run : o.runs) {
    for (const BenchTopic topic : o.topics) {
      for (int n : o.subjects) {
        if (wake.stop_requested()) break;
        const RunVendors v = vendors_of(run);
        E2EResult r = run_e2e(v, topic, n, domain(), o.duration_s, o.log_dir, wake);
        if (const FloorResult* f = floor_of(floors, v)) r.floor_rtt_p50_us = us(f->rtt.percentile(0.5));
        const double skel_rate = r.rate_per_subject_hz * static_cast<double>(r.subjects_seen);
        fmt::print("  {:<26} {:<6} {:4} {:9.0f} {:9.0f} {:9.0f} {:7.2f} {:6} {:6.1f} {:8.1f}{}{}\n", r.label,
                   name(topic), n, n * 15 * 40.0, r.load_rate, skel_rate, r.rate_per_subject_hz, r.missing,
                   r.fusion_cpu_percent, r.fusion.peak_rss_mb, r.error.empty() ? "" : "  ! ", r.error);
        std::fflush(stdout);
        all_ok &= r.error.empty();
        results.push_back(std::move(r));
      }
    }
  }
  fmt::print("\nLatency per stage, p50 / p99 [µs] (the completing sample's path: receive = its DDS hop into the\n"
             "fusion, queue = callback → fusion loop, solve, write, skeleton hop = fusion write → reader)\n");
  fmt::print("  {:<26} {:<6} {:>4} {:>13} {:>13} {:>6} {:>13} {:>11} {:>11} {:>11} {:>13}\n", "imu→fusion→reader", "topic", "subj",
             "from first", "completing", "×floor", "receive", "queue", "solve", "write", "skeleton hop");
  auto pair = [](double a, double b) { return fmt::format("{:.0f}/{:.0f}", a, b); };
  for (const auto& r : results) {
    auto st = [&](const char* k) {
      const auto it = r.fusion_stages.find(k);
      return it == r.fusion_stages.end() ? std::string("-") : pair(it->second.p50_us, it->second.p99_us);
    };
    const double comp50 = us(r.latency_completing.percentile(0.5));
    fmt::print("  {:<26} {:<6} {:4} {:>13} {:>13} {:>6.2f} {:>13} {:>11} {:>11} {:>11} {:>13}\n", r.label, name(r.topic), r.subjects,
               pair(us(r.latency.percentile(0.5)), us(r.latency.percentile(0.99))),
               pair(comp50, us(r.latency_completing.percentile(0.99))),
               r.floor_rtt_p50_us > 0 ? comp50 / r.floor_rtt_p50_us : 0.0, st("receive"), st("queue"), st("solve"),
               st("write"), pair(us(r.skeleton_hop.percentile(0.5)), us(r.skeleton_hop.percentile(0.99))));
  }
  std::vector<StartupResult> startups;
  if (o.startup_repetitions > 0) {
    fmt::print("\nStart-up: fusion, IMU and reader processes started together → first skeleton [ms] ({} times)\n",
               o.startup_repetitions);
    for (const BenchRun run : o.runs) {
      if (wake.stop_requested()) break;
      StartupResult st = measure_startup(vendors_of(run), domain(), o.startup_repetitions, o.log_dir, wake);
      fmt::print("  {:<26} median {:6.0f}  max {:6.0f}{}{}\n", st.label, median(st.first_skeleton_ms),
                 st.first_skeleton_ms.empty() ? 0.0 : *std::max_element(st.first_skeleton_ms.begin(), st.first_skeleton_ms.end()),
                 st.error.empty() ? "" : "  ! ", st.error);
      all_ok &= st.error.empty();
      startups.push_back(std::move(st));
    }
  }
  fmt::print("\nlost = frames of the measured window (after 1 s warm-up, before the load stops) not received;\n"
             "CPU% = fusion process CPU time / wall time (100% = one core of 2); sent/s = what the load\n"
             "generator achieved (all three processes share this machine's 2 cores); ×floor = completing p50 /\n"
             "the floor's round-trip p50 of the same vendors (the two hops without the fusion).\n");
  if (!o.json.empty()) io::write_text_file(o.json, results_json(floors, results, startups));
  return all_ok && !wake.stop_requested() ? 0 : 1;
}

}  // namespace

void register_bench(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<BenchOptions>();
  auto* sub = app.add_subcommand(
      "bench",
      "Measure end-to-end latency (IMU sample written → skeleton received by a separate process),\n"
      "achieved rates, lost frames and the fusion process's CPU and peak memory, for N simulated\n"
      "subjects × 15 sensors at 40 Hz, per vendor and cross-vendor, next to the bare DDS round-trip\n"
      "floor measured in the same run. Loopback only. Takes about (runs × subject counts × duration).");
  sub->add_option("--subjects", o->subjects, "Comma-separated subject counts")
      ->delimiter(',')
      ->check(CLI::Range(1, 1000))
      ->default_str("1,10,100,200");
  enum_names(sub->add_option("--runs", o->runs,
                             "Comma-separated runs: fastdds, cyclone (all three processes on that vendor), cross "
                             "(Fast DDS IMU → Cyclone fusion → Fast DDS reader), cross2 (the reverse)")
                 ->delimiter(','),
             kBenchRunNames, "fastdds,cyclone,cross");
  enum_names(sub->add_option("--topics", o->topics,
                             "Comma-separated: sensor (one ImuSample per sensor on twistmocap/imu, as IMU nodes "
                             "publish), hub (one ImuHubSample of all 15 sensors per subject and tick on "
                             "twistmocap/imu_hub, as a body-worn hub does)")
                 ->delimiter(','),
             kBenchTopicNames, "sensor,hub");
  sub->add_option("--duration", o->duration_s, "Measured seconds per run (after 1 s warm-up)")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  sub->add_option("--domain", o->domain, "First DDS domain id; the runs use this one and the next 15")
      ->check(CLI::Range(0, 216))
      ->capture_default_str();
  sub->add_option("--floor-samples", o->floor_samples, "Ping-pong round trips per vendor for the floor")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  sub->add_option("--startup", o->startup_repetitions,
                  "Time to the first skeleton with all processes started together, this many times per run (0: skip)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  sub->add_option("--json", o->json, "Also write the results as JSON to this file");
  sub->add_option("--log-dir", o->log_dir, "Where the fusion processes' logs go")->capture_default_str();
  sub->callback([o, &exit_code] { exit_code = guarded("bench", [&] { return run_bench(*o); }); });

  // Helpers the bench starts as separate processes (hidden from --help).
  auto h = std::make_shared<HelperOptions>();
  auto* load = app.add_subcommand("bench-load", "bench helper: N subjects of simulated IMU samples")->group("");
  add_vendor_option(*load, "--dds", h->vendor, "DDS vendor")->required();
  load->add_option("--domain", h->domain)->required();
  load->add_option("--subjects", h->subjects)->check(CLI::Range(1, 1000));
  load->add_option("--duration", h->duration_s);
  load->add_flag("--hub", h->hub);
  load->callback([h, &exit_code] { exit_code = guarded("bench-load", [&] { return run_load(*h); }); });
  auto* pong = app.add_subcommand("bench-pong", "bench helper: echoes pings")->group("");
  add_vendor_option(*pong, "--dds", h->vendor, "DDS vendor")->required();
  pong->add_option("--domain", h->domain)->required();
  pong->add_option("--duration", h->duration_s);
  pong->callback([h, &exit_code] { exit_code = guarded("bench-pong", [&] { return run_pong(*h); }); });
}

}  // namespace twistmocap::cli
