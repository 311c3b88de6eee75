// twistmocap bench: end-to-end latency and throughput of the distributed pipeline, next to
// the bare DDS round-trip floor measured in the same run (a benchmark, not a test).
//
//   load generator process ──ImuSample──► fusion process ──Skeleton──► this process
//   (N subjects × 15 sensors at 40 Hz)     (twistmocap fusion)          (latency, gaps)
//
// Latency of a frame = arrival here − publish stamp of the first IMU sample of that frame
// (Skeleton::first_sample_publish_stamp_ns): every process is on this host's CLOCK_REALTIME.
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
  std::string vendor;
  std::size_t sent = 0, received = 0;
  nodes::LatencyStats rtt;
};

FloorResult measure_floor(bus::Vendor vendor, int domain, int samples, const Wakeup& wake) {
  FloorResult r;
  r.vendor = std::string(bus::name(vendor));
  ChildProcess pong({self_executable(), "bench-pong", "--dds", r.vendor, "--domain", std::to_string(domain),
                     "--duration", "60"},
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
  auto writer = p->make_writer<bus::ImuSample>();
  // Precompute one subject's 40 Hz quaternions (noise-free: the load is what is measured).
  const BodyModel model = make_body_model(1.75);
  const auto motion = make_builtin_motion("upper_limb");
  const auto mounts = make_mounts(model, default_sensor_map(), Placement::Tidy);
  ImuSimParams sp;
  sp.rate_hz = 40.0;
  ImuSimulator sim(model, *motion, mounts, sp);
  const ImuRecording rec = sim.run();
  const std::size_t frames = rec.sensors.front().t_ns.size();
  writer->wait_for_matched(1, 10s);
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
      for (const auto& sr : rec.sensors) {
        const Eigen::Quaterniond& q = sr.earth_R_sensor[f];
        s.subject_id = static_cast<std::uint32_t>(subj);
        s.sensor_id = sr.mount.sensor;
        s.sequence_number = k;
        s.sensor_stamp_ns = tick;
        s.publish_stamp_ns = now_ns();
        s.earth_R_sensor = {q.w(), q.x(), q.y(), q.z()};
        writer->write(s);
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

struct E2EResult {
  std::string label;
  int subjects = 0;
  double duration_s = 0;
  std::uint64_t frames = 0, expected = 0, missing = 0, subjects_seen = 0;
  double rate_per_subject_hz = 0;
  double load_rate = 0;  ///< samples/s the load generator achieved (60 000 wanted at 100 subjects)
  nodes::LatencyStats latency;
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
  std::vector<int> subjects{1, 10, 100};
  std::vector<BenchRun> runs{BenchRun::FastDds, BenchRun::Cyclone, BenchRun::Cross};
  double duration_s = 10.0;
  int domain = 210;
  int floor_samples = 2000;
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

E2EResult run_e2e(const RunVendors& v, int subjects, int domain, double duration_s, const std::string& log_dir,
                  Wakeup& wake) {
  E2EResult r;
  r.subjects = subjects;
  r.duration_s = duration_s;
  r.label = fmt::format("{}→{}→{}", bus::name(v.imu), bus::name(v.fusion), bus::name(v.reader));
  const std::string exe = self_executable();
  const std::string d = std::to_string(domain);
  const std::string log = log_dir + "/fusion-" + d + ".log", load_log = log_dir + "/load-" + d + ".log";
  ChildProcess fusion({exe, "fusion", "--dds", std::string(bus::name(v.fusion)), "--domain", d},
                      {ChildProcess::Output::File, log, {}});
  auto p = bus::make_participant(local_options(v.reader, domain, "twistmocap-bench-reader"));
  // Written under the Wakeup's lock (the reader's thread), read under it or once the reader is gone.
  std::map<std::uint32_t, nodes::StreamStats> streams;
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
    });
  };
  auto reader = p->make_reader<bus::Skeleton>(ro);
  if (!reader->wait_for_matched(1, 15s)) {
    r.error = "fusion process did not appear (log: " + log + ")";
    return r;
  }
  const double warmup_s = 1.0;
  ChildProcess load({exe, "bench-load", "--dds", std::string(bus::name(v.imu)), "--domain", d, "--subjects",
                     std::to_string(subjects), "--duration", std::to_string(duration_s + warmup_s)},
                    {ChildProcess::Output::File, load_log, {}});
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

/// The results as JSON (docs/benchmarks.md), the numbers as the tables print them.
std::string results_json(const std::vector<FloorResult>& floors, const std::vector<E2EResult>& results) {
  nlohmann::ordered_json floor = nlohmann::ordered_json::array(), e2e = nlohmann::ordered_json::array();
  for (const auto& f : floors)
    floor.push_back({{"vendor", f.vendor},
                     {"samples", f.received},
                     {"rtt_p50_us", us(f.rtt.percentile(0.5))},
                     {"rtt_p99_us", us(f.rtt.percentile(0.99))},
                     {"rtt_max_us", us(f.rtt.max())}});
  for (const auto& r : results)
    e2e.push_back({{"run", r.label},
                   {"subjects", r.subjects},
                   {"frames", r.frames},
                   {"expected", r.expected},
                   {"lost", r.missing},
                   {"rate_per_subject_hz", r.rate_per_subject_hz},
                   {"p50_us", us(r.latency.percentile(0.5))},
                   {"p99_us", us(r.latency.percentile(0.99))},
                   {"max_us", us(r.latency.max())},
                   {"fusion_cpu_percent", r.fusion_cpu_percent},
                   {"fusion_peak_rss_mb", r.fusion.peak_rss_mb},
                   {"load_samples_per_s", r.load_rate},
                   {"error", r.error}});
  const nlohmann::ordered_json j = {{"floor", std::move(floor)}, {"end_to_end", std::move(e2e)}};
  return j.dump(2) + "\n";
}

int run_bench(const BenchOptions& o) {
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); }, [&wake] { wake.notify(); });
  int domain = o.domain;
  fmt::print("DDS round-trip floor: ImuSample ping-pong between two processes, best effort, loopback\n");
  fmt::print("  {:<8} {:>8} {:>10} {:>10} {:>10} {:>12}\n", "vendor", "samples", "rtt p50", "rtt p99", "rtt max",
             "one-way p50");
  std::vector<FloorResult> floors;
  for (auto v : {bus::Vendor::FastDds, bus::Vendor::Cyclone}) {
    if (wake.stop_requested()) break;
    FloorResult f = measure_floor(v, domain++, o.floor_samples, wake);
    fmt::print("  {:<8} {:8} {:8.1f} µs {:8.1f} µs {:8.1f} µs {:10.1f} µs\n", f.vendor, f.received,
               us(f.rtt.percentile(0.5)), us(f.rtt.percentile(0.99)), us(f.rtt.max()), us(f.rtt.percentile(0.5)) / 2.0);
    floors.push_back(std::move(f));
  }
  std::fflush(stdout);
  fmt::print("\nEnd to end: IMU sample written → skeleton received (3 processes, 15 sensors/subject, 40 Hz)\n");
  fmt::print("  {:<26} {:>4} {:>9} {:>9} {:>9} {:>7} {:>9} {:>9} {:>9} {:>6} {:>6} {:>8}\n", "imu→fusion→reader", "subj",
             "samples/s", "sent/s", "skel/s", "Hz/subj", "p50", "p99", "max", "lost", "CPU%", "peak MB");
  std::vector<E2EResult> results;
  bool all_ok = true;
  for (const BenchRun run : o.runs) {
    for (int n : o.subjects) {
      if (wake.stop_requested()) break;
      E2EResult r = run_e2e(vendors_of(run), n, domain++, o.duration_s, o.log_dir, wake);
      const double skel_rate = r.rate_per_subject_hz * static_cast<double>(r.subjects_seen);
      fmt::print("  {:<26} {:4} {:9.0f} {:9.0f} {:9.0f} {:7.2f} {:7.0f} µs {:7.0f} µs {:7.0f} µs {:6} {:6.1f} {:8.1f}{}{}\n",
                 r.label, n, n * 15 * 40.0, r.load_rate, skel_rate, r.rate_per_subject_hz,
                 us(r.latency.percentile(0.5)), us(r.latency.percentile(0.99)), us(r.latency.max()), r.missing,
                 r.fusion_cpu_percent, r.fusion.peak_rss_mb, r.error.empty() ? "" : "  ! ", r.error);
      std::fflush(stdout);
      all_ok &= r.error.empty();
      results.push_back(std::move(r));
    }
  }
  fmt::print("\nlost = frames of the measured window (after 1 s warm-up, before the load stops) not received;\n"
             "CPU% = fusion process CPU time / wall time (100% = one core of 2); sent/s = what the load\n"
             "generator achieved (all three processes share this machine's 2 cores).\n");
  if (!o.json.empty()) io::write_text_file(o.json, results_json(floors, results));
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
      ->default_str("1,10,100");
  enum_names(sub->add_option("--runs", o->runs,
                             "Comma-separated runs: fastdds, cyclone (all three processes on that vendor), cross "
                             "(Fast DDS IMU → Cyclone fusion → Fast DDS reader), cross2 (the reverse)")
                 ->delimiter(','),
             kBenchRunNames, "fastdds,cyclone,cross");
  sub->add_option("--duration", o->duration_s, "Measured seconds per run (after 1 s warm-up)")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  sub->add_option("--domain", o->domain, "First DDS domain id; each run uses the next one")
      ->check(CLI::Range(0, 200))
      ->capture_default_str();
  sub->add_option("--floor-samples", o->floor_samples, "Ping-pong round trips per vendor for the floor")
      ->check(CLI::Range(10, 1000000))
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
  load->callback([h, &exit_code] { exit_code = guarded("bench-load", [&] { return run_load(*h); }); });
  auto* pong = app.add_subcommand("bench-pong", "bench helper: echoes pings")->group("");
  add_vendor_option(*pong, "--dds", h->vendor, "DDS vendor")->required();
  pong->add_option("--domain", h->domain)->required();
  pong->add_option("--duration", h->duration_s);
  pong->callback([h, &exit_code] { exit_code = guarded("bench-pong", [&] { return run_pong(*h); }); });
}

}  // namespace twistmocap::cli
