// twistmocap soak: the distributed pipeline run for a long time as separate processes on
// loopback, every process's memory watched — does anything grow, lose frames or leak?
//
//   N × `twistmocap imu --loop` ──ImuSample──► `twistmocap fusion` ──Skeleton──► `twistmocap echo --reliable`
//   (one process per subject, as deployed)                          └─────────► `twistmocap dashboard`
//
// Real `imu` processes rather than the bench's load generator: the soak is about the processes
// a ward runs (each subject's IMU node with its own participant, timers and writer), and a leak in
// a bench helper would prove nothing. The reader is echo with the SkeletonReliable QoS (reliable,
// keep last 40 = 1 s): a frame it misses is a gap in frame_sequence. Every second this process
// reads each child's VmRSS (/proc/PID/status); at the end it fits a line to each series after the
// warm-up (soak_support.hpp) and stops the children with SIGTERM — they shut down through their
// own signal handling, so in an ASan/LSan build (--bin build-asan/bin) the leak check runs at
// their exit and its report lands in their log.

#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bus_cli_options.hpp"
#include "child_process.hpp"
#include "cli_enums.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "soak_support.hpp"
#include "twistmocap/io/csv.hpp"

namespace twistmocap::cli {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct SoakOptions {
  std::optional<bus::Vendor> vendor;
  int subjects = 10;
  double duration_s = 600.0;
  std::optional<double> warmup_s;  ///< nullopt: 20 % of the duration, at most 120 s
  std::string bin;                 ///< directory of the twistmocap to run (empty: this one's)
  std::string json;
  std::string out_dir;             ///< empty: /tmp/twistmocap-soak-<vendor>-<domain>
  int domain = 126;
  bool dashboard = true;
  nodes::ImuSource source = nodes::ImuSource::Quaternion;
  std::string motion = "full_body";
  double flat_kb_per_min = 8.0;
  double grace_s = 30.0;
};

/// One child and what was sampled of it.
struct Proc {
  std::string label, role;  ///< role: imu, fusion, echo, dashboard
  std::uint32_t subject = 0;
  std::string log;
  ChildProcess child;
  std::vector<double> t_s, rss_kb;
  std::uint64_t hwm_kb = 0;
  double cpu_first_s = -1, cpu_last_s = 0, t_cpu_first = 0, t_cpu_last = 0;
  bool instrumented = false;  ///< libasan is mapped into it
  bool maps_checked = false;
  std::optional<int> exit_status;
  bool exited_early = false;
};

struct ProcSample {
  double rss_kb = 0;
  std::uint64_t hwm_kb = 0;
  double cpu_s = 0;
};

/// VmRSS, VmHWM and user+system CPU time of a running process; nullopt once it is gone.
std::optional<ProcSample> sample_process(int pid) {
  ProcSample s;
  bool have_rss = false;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) {
      s.rss_kb = std::stod(line.substr(6));
      have_rss = true;
    } else if (line.rfind("VmHWM:", 0) == 0) {
      s.hwm_kb = std::stoull(line.substr(6));
    }
  }
  if (!have_rss) return std::nullopt;  // gone, or a zombie (no memory any more)
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (std::getline(stat, line)) {
    // Fields after the ")" of the command name: state is field 3; utime 14, stime 15.
    std::istringstream is(line.substr(line.rfind(')') + 2));
    std::vector<std::string> f;
    for (std::string x; is >> x;) f.push_back(x);
    if (f.size() > 13)
      s.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
  return s;
}

bool maps_libasan(int pid) {
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  for (std::string line; std::getline(maps, line);)
    if (line.find("libasan") != std::string::npos) return true;
  return false;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string loadavg() {
  std::string s = read_all("/proc/loadavg");
  return s.substr(0, s.find(' ', s.find(' ', s.find(' ') + 1) + 1));  // the 1, 5 and 15 min averages
}

/// ASAN_OPTIONS for the children (before any thread exists: setenv is not thread-safe): the
/// caller's, plus — unless the caller set them — detect_leaks=1 (the leak check at exit), atexit=1
/// (exit statistics: the proof that the at-exit handlers, the leak check among them, ran) and
/// new_delete_type_mismatch=0: Fast DDS 2.9's own ~RTPSWriter deletes through the wrong type
/// (libfastrtps, not our code; measured: every Fast DDS process aborted there at exit, before the
/// leak check), as the asan test preset already says.
void prepare_sanitizer_environment() {
  const char* existing = std::getenv("ASAN_OPTIONS");
  std::string opts = existing ? existing : "";
  for (const char* kv : {"detect_leaks=1", "atexit=1", "new_delete_type_mismatch=0"}) {
    const std::string key = std::string(kv).substr(0, std::string(kv).find('=') + 1);
    if (opts.find(key) == std::string::npos) opts += (opts.empty() ? "" : ":") + std::string(kv);
  }
  ::setenv("ASAN_OPTIONS", opts.c_str(), 1);
}

enum class Verdict { Flat, Growing, Undecided };
const char* name(Verdict v) { return v == Verdict::Flat ? "flat" : v == Verdict::Growing ? "GROWING" : "undecided"; }

/// A fit over less than this says nothing about a leak (start-up still allocates): no verdict.
constexpr double kMinFitSpanS = 60.0;

/// Flat: 95 % sure the growth is below the threshold; growing: 95 % sure it is above;
/// undecided: the interval spans the threshold (too noisy), or the fit spans < kMinFitSpanS.
Verdict judge(const LineFit& f, double span_s, double threshold_kb_per_min) {
  if (!f.valid || span_s < kMinFitSpanS) return Verdict::Undecided;
  if (f.slope_ci95_high * 60.0 <= threshold_kb_per_min) return Verdict::Flat;
  if (f.slope_ci95_low * 60.0 > threshold_kb_per_min) return Verdict::Growing;
  return Verdict::Undecided;
}

/// SIGTERM to all, then each waited for up to `grace` (stop() = SIGTERM again, then SIGKILL, only
/// for one still running: a second SIGTERM during an orderly shutdown could meet a restored
/// default handler and kill it before its leak check).
void stop_all(std::vector<Proc*> procs, std::chrono::milliseconds grace) {
  for (Proc* p : procs)
    if (!p->exit_status && !p->child.poll()) ::kill(p->child.pid(), SIGTERM);
  const auto deadline = Clock::now() + grace;
  for (Proc* p : procs) {
    if (p->exit_status) continue;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    auto st = p->child.wait_for(std::max(left, std::chrono::milliseconds(0)));
    p->exit_status = st ? *st : p->child.stop(std::chrono::milliseconds(1000));
  }
}

nlohmann::ordered_json fit_json(const LineFit& f) {
  return {{"valid", f.valid},
          {"points", f.n},
          {"slope_kb_per_min", f.slope * 60.0},
          {"slope_ci95_kb_per_min", {f.slope_ci95_low * 60.0, f.slope_ci95_high * 60.0}},
          {"residual_sd_kb", f.residual_sd},
          {"lag1_autocorrelation", f.lag1_autocorrelation}};
}

int run_soak(const SoakOptions& o) {
  prepare_sanitizer_environment();
  Wakeup wake;
  StopOnSignal signals([&wake] { wake.request_stop(); }, [&wake] { wake.notify(); });
  namespace fs = std::filesystem;
  const std::string bin = o.bin.empty() ? fs::path(self_executable()).parent_path().string() : o.bin;
  const std::string exe = (fs::path(bin) / "twistmocap").string();
  if (::access(exe.c_str(), X_OK) != 0) throw std::invalid_argument("--bin " + bin + ": no executable twistmocap in it");
  const std::string vendor(bus::name(*o.vendor));
  const std::string d = std::to_string(o.domain);
  const std::string out = o.out_dir.empty() ? fmt::format("/tmp/twistmocap-soak-{}-{}", vendor, o.domain) : o.out_dir;
  fs::create_directories(out);
  const double warmup_s = o.warmup_s ? *o.warmup_s : std::min(120.0, 0.2 * o.duration_s);
  const std::string load_start = loadavg();

  // Reader and dashboard first, then the fusion, then the subjects (each waits for a matched
  // reader before its motion starts): by the first skeleton the reader has long been matched.
  std::vector<std::unique_ptr<Proc>> procs;
  auto start = [&](std::string label, std::string role, std::uint32_t subject, std::vector<std::string> args) {
    auto p = std::make_unique<Proc>();
    p->label = std::move(label);
    p->role = std::move(role);
    p->subject = subject;
    p->log = out + "/" + p->label + ".log";
    args.insert(args.begin(), {exe, p->role, "--dds", vendor, "--domain", d});
    p->child = ChildProcess(args, {ChildProcess::Output::File, p->log, {}});
    procs.push_back(std::move(p));
    return procs.back().get();
  };
  Proc* echo = start("echo", "echo", 0, {"--reliable", "--no-live"});
  if (o.dashboard)
    start("dashboard", "dashboard", 0, {"--port", "0", "--read-only", "--quiet", "--record-dir", out + "/recordings"});
  Proc* fusion = start("fusion", "fusion", 0, {});
  std::vector<Proc*> imus;
  for (int s = 1; s <= o.subjects; ++s)
    imus.push_back(start(fmt::format("imu-{}", s), "imu", static_cast<std::uint32_t>(s),
                         {"--subject", std::to_string(s), "--source", std::string(name_in(kImuSourceNames, o.source)),
                          "--motion", o.motion, "--loop", "--wait-for-readers", "1", "--wait-timeout", "30"}));
  fmt::print("twistmocap soak: {} subject(s), {}, domain {}, {:g} s (fit after {:g} s), binaries {}, logs in {}\n",
             o.subjects, vendor, o.domain, o.duration_s, warmup_s, bin, out);
  std::fflush(stdout);

  // Every second: each child's RSS and CPU time; a child that ends early ends the run.
  const auto t0 = Clock::now();
  std::string error;
  for (long k = 0;; ++k) {
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    for (auto& p : procs) {
      if (p->exit_status) continue;
      const auto s = sample_process(p->child.pid());
      if (!s) continue;
      if (!p->maps_checked) {
        p->instrumented = maps_libasan(p->child.pid());
        p->maps_checked = true;
      }
      p->t_s.push_back(t);
      p->rss_kb.push_back(s->rss_kb);
      p->hwm_kb = std::max(p->hwm_kb, s->hwm_kb);
      if (p->cpu_first_s < 0) {
        p->cpu_first_s = s->cpu_s;
        p->t_cpu_first = t;
      }
      p->cpu_last_s = s->cpu_s;
      p->t_cpu_last = t;
    }
    if (t >= o.duration_s || wake.stop_requested()) break;
    const bool ended = wake.wait_until(t0 + std::chrono::seconds(k + 1), [&] {
      return std::any_of(procs.begin(), procs.end(), [](const auto& p) { return p->child.poll().has_value(); });
    });
    if (ended) {
      for (auto& p : procs)
        if (auto st = p->child.poll()) {
          p->exit_status = st;
          p->exited_early = true;
          error += fmt::format("{}{} ended early (status {}, log {})", error.empty() ? "" : "; ", p->label, *st, p->log);
        }
      break;
    }
  }
  const double ran_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (wake.stop_requested()) error += std::string(error.empty() ? "" : "; ") + "stopped by signal";

  // Orderly stop: the subjects, then (their last frames released and read) the fusion, then the readers.
  const auto grace = std::chrono::milliseconds(static_cast<long>(o.grace_s * 1000));
  stop_all(imus, grace);
  std::this_thread::sleep_for(500ms);  // loopback delivers a reliable frame in well under 100 ms
  stop_all({fusion}, grace);
  std::this_thread::sleep_for(500ms);
  std::vector<Proc*> readers;
  for (auto& p : procs)
    if (p->role == "echo" || p->role == "dashboard") readers.push_back(p.get());
  stop_all(readers, grace);
  const std::string load_end = loadavg();

  // What the children printed: their counts, and their sanitizers' reports.
  const auto fusion_counts = parse_fusion_summary(read_all(fusion->log));
  const auto echo_counts = parse_echo_summary(read_all(echo->log));
  nlohmann::ordered_json jprocs = nlohmann::ordered_json::array(), jsubjects = nlohmann::ordered_json::array();
  bool ok = error.empty();
  std::uint64_t leaks = 0, leak_checked = 0, instrumented = 0;
  fmt::print("\n  {:<10} {:>8} {:>8} {:>8} {:>22} {:>8} {:>10} {:>6} {:>6}  {}\n", "process", "start MB", "end MB",
             "peak MB", "slope KB/min [95 %]", "resid KB", "verdict", "CPU%", "exit", "leak check");
  for (auto& p : procs) {
    // The fit after the warm-up.
    std::vector<double> x, y;
    for (std::size_t i = 0; i < p->t_s.size(); ++i)
      if (p->t_s[i] >= warmup_s) {
        x.push_back(p->t_s[i]);
        y.push_back(p->rss_kb[i]);
      }
    const LineFit f = fit_line(x, y);
    const Verdict v = judge(f, x.empty() ? 0.0 : x.back() - x.front(), o.flat_kb_per_min);
    const double cpu = p->t_cpu_last > p->t_cpu_first
                           ? 100.0 * (p->cpu_last_s - p->cpu_first_s) / (p->t_cpu_last - p->t_cpu_first) : 0.0;
    const SanitizerReport sr = parse_sanitizer_log(read_all(p->log));
    const bool sanitized = p->instrumented || sr.exit_stats || sr.leak_report;
    const int status = p->exit_status.value_or(-1);
    std::string check = "not instrumented";
    if (sanitized) {
      ++instrumented;
      if (sr.leak_report) check = fmt::format("LEAK {} B in {} allocation(s)", sr.leaked_bytes, sr.leaked_allocations);
      else if (sr.exit_stats) check = "0 leaks";
      else check = "did not run (no exit statistics: killed?)";
      if (sr.leak_report || sr.exit_stats) ++leak_checked;
      if (sr.leak_report) ++leaks;
      if (sr.asan_errors || sr.ubsan_errors)
        check += fmt::format(", {} ASan / {} UBSan error(s)", sr.asan_errors, sr.ubsan_errors);
      ok &= !sr.leak_report && sr.exit_stats && sr.asan_errors == 0 && sr.ubsan_errors == 0;
    }
    // Under ASan the RSS is its quarantine filling (256 MB by default): only LSan judges there.
    ok &= status == 0 && (v != Verdict::Growing || sanitized) && !p->rss_kb.empty();
    // Start: where the fit starts (after the warm-up; the first sample is taken just after exec).
    const double first_kb = p->rss_kb.empty() ? 0 : p->rss_kb.front();
    const double start_kb = y.empty() ? first_kb : y.front(), end_kb = p->rss_kb.empty() ? 0 : p->rss_kb.back();
    const double peak_kb = std::max<double>(static_cast<double>(p->hwm_kb),
                                            p->rss_kb.empty() ? 0 : *std::max_element(p->rss_kb.begin(), p->rss_kb.end()));
    fmt::print("  {:<10} {:8.1f} {:8.1f} {:8.1f} {:>22} {:8.1f} {:>10} {:6.1f} {:6}  {}\n", p->label, start_kb / 1024,
               end_kb / 1024, peak_kb / 1024,
               f.valid ? fmt::format("{:+.1f} [{:+.1f}, {:+.1f}]", f.slope * 60, f.slope_ci95_low * 60, f.slope_ci95_high * 60)
                       : std::string("-"),
               f.residual_sd, sanitized ? "(ASan)" : name(v), cpu, status, check);
    jprocs.push_back({{"label", p->label},
                      {"role", p->role},
                      {"subject", p->subject},
                      {"pid", p->child.pid()},
                      {"log", p->log},
                      {"exit_status", status},
                      {"exited_early", p->exited_early},
                      {"first_rss_kb", first_kb},
                      {"start_rss_kb", start_kb},
                      {"end_rss_kb", end_kb},
                      {"peak_rss_kb", peak_kb},
                      {"fit", fit_json(f)},
                      {"verdict", sanitized ? "not judged (ASan quarantine)" : name(v)},
                      {"cpu_percent", cpu},
                      {"sanitizer",
                       {{"instrumented", sanitized},
                        {"leak_check_ran", sr.leak_report || sr.exit_stats},
                        {"leak_report", sr.leak_report},
                        {"leaked_bytes", sr.leaked_bytes},
                        {"leaked_allocations", sr.leaked_allocations},
                        {"first_leak_stack", sr.first_leak_frames},
                        {"asan_errors", sr.asan_errors},
                        {"ubsan_errors", sr.ubsan_errors}}},
                      {"t_s", p->t_s},
                      {"rss_kb", p->rss_kb}});
  }
  fmt::print("\n  {:<8} {:>12} {:>10} {:>10} {:>6} {:>12}\n", "subject", "IMU samples", "published", "received",
             "lost", "unreceived");
  std::uint64_t lost_total = 0, received_total = 0, published_total = 0;
  for (Proc* imu : imus) {
    const std::uint32_t s = imu->subject;
    const auto samples = parse_imu_summary(read_all(imu->log));
    const auto pub_it = fusion_counts.find(s);
    const auto rec_it = echo_counts.find(s);
    const std::uint64_t published = pub_it == fusion_counts.end() ? 0 : pub_it->second;
    const EchoSubjectCounts rec = rec_it == echo_counts.end() ? EchoSubjectCounts{} : rec_it->second;
    // Lost: gaps in frame_sequence at the reliable reader. Unreceived: published − received,
    // which also counts frames written before the reader matched (none, if the start order held).
    const std::uint64_t unreceived = published > rec.frames ? published - rec.frames : 0;
    lost_total += rec.missing;
    received_total += rec.frames;
    published_total += published;
    ok &= rec.frames > 0 && rec.missing == 0;
    fmt::print("  {:<8} {:>12} {:>10} {:>10} {:>6} {:>12}\n", s, samples ? std::to_string(*samples) : "?", published,
               rec.frames, rec.missing, unreceived);
    jsubjects.push_back({{"subject", s},
                         {"imu_samples_published", samples.value_or(0)},
                         {"frames_published", published},
                         {"frames_received", rec.frames},
                         {"frames_lost", rec.missing},
                         {"gaps", rec.gaps},
                         {"frames_unreceived", unreceived}});
  }
  fmt::print("\n{} frames received of {} published, {} lost (gaps at the reliable reader); leak check: {}; "
             "load average {} → {}\n",
             received_total, published_total, lost_total,
             instrumented == 0 ? std::string("not an ASan build")
                               : fmt::format("{} of {} instrumented processes checked, {} with leaks", leak_checked,
                                             instrumented, leaks),
             load_start, load_end);
  fmt::print("slope: least squares over the samples after {:g} s, 95 % interval widened for the residuals' "
             "autocorrelation; flat = its upper end ≤ {:g} KB/min, GROWING = its lower end above (no verdict on a fit\n"
             "shorter than {:g} s); start MB = at the end of the warm-up; CPU% of one core, between the first and last sample\n",
             warmup_s, o.flat_kb_per_min, kMinFitSpanS);
  if (!error.empty()) fmt::print(stderr, "twistmocap soak: {}\n", error);
  const nlohmann::ordered_json j = {{"config",
                                     {{"dds", vendor},
                                      {"subjects", o.subjects},
                                      {"duration_s", o.duration_s},
                                      {"ran_s", ran_s},
                                      {"warmup_s", warmup_s},
                                      {"bin", bin},
                                      {"domain", o.domain},
                                      {"imu_source", std::string(name_in(kImuSourceNames, o.source))},
                                      {"motion", o.motion},
                                      {"dashboard", o.dashboard},
                                      {"flat_kb_per_min", o.flat_kb_per_min},
                                      {"asan_options", std::getenv("ASAN_OPTIONS") ? std::getenv("ASAN_OPTIONS") : ""},
                                      {"loadavg_start", load_start},
                                      {"loadavg_end", load_end},
                                      {"out_dir", out}}},
                                    {"processes", std::move(jprocs)},
                                    {"subjects", std::move(jsubjects)},
                                    {"totals",
                                     {{"frames_published", published_total},
                                      {"frames_received", received_total},
                                      {"frames_lost", lost_total},
                                      {"instrumented_processes", instrumented},
                                      {"leak_checks_ran", leak_checked},
                                      {"processes_with_leaks", leaks}}},
                                    {"error", error},
                                    {"ok", ok}};
  io::write_text_file(o.json.empty() ? out + "/soak.json" : o.json, j.dump(1) + "\n");
  return ok ? 0 : 1;
}

}  // namespace

void register_soak(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SoakOptions>();
  auto* sub = app.add_subcommand(
      "soak",
      "Run the pipeline for a long time and watch it: N `twistmocap imu --loop` processes (one per subject), one\n"
      "fusion, a reliable skeleton reader (`echo --reliable`) and the dashboard, as separate processes on loopback\n"
      "in their own DDS domain. Every second it samples each process's RSS; at the end it reports per process the\n"
      "start/end/peak RSS, the slope of a least-squares line after the warm-up (KB/min, 95 % interval widened for\n"
      "the samples' autocorrelation) and a verdict, CPU%, the exit status, and — for an ASan build's binaries\n"
      "(--bin build-asan/bin) — LeakSanitizer's result at each process's exit (SIGTERM: they shut down cleanly);\n"
      "per subject the frames published, received and lost (gaps in frame_sequence). Exit 1 if a frame was lost,\n"
      "a process leaked, grew (not judged under ASan: its quarantine fills), failed or ended early. Logs and soak.json in --out-dir. docs/benchmarks.md \"Soak\"");
  add_vendor_option(*sub, "--dds", o->vendor, "DDS vendor of every process (fastdds | cyclone)")->required();
  sub->add_option("--subjects", o->subjects, "Subjects (one IMU process each)")->check(CLI::Range(1, 100))->capture_default_str();
  sub->add_option("--duration", o->duration_s, "Seconds to run (sampled once a second)")
      ->check(CLI::Range(2.0, 86400.0))
      ->capture_default_str();
  sub->add_option("--warmup", o->warmup_s, "Seconds left out of the slope fit (default: 20 % of --duration, at most 120)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--bin", o->bin,
                  "Directory of the twistmocap binary the children run, e.g. build-asan/bin for the ASan/LSan build "
                  "(default: this binary's)");
  sub->add_option("--json", o->json, "Write the results (with every RSS series) here (default: <out-dir>/soak.json)");
  sub->add_option("--out-dir", o->out_dir, "Children's logs (stdout and stderr, sanitizer reports) go here "
                                           "(default: /tmp/twistmocap-soak-<dds>-<domain>)");
  sub->add_option("--domain", o->domain, "DDS domain id of the run (keep it apart from anything else running)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  sub->add_flag("!--no-dashboard", o->dashboard, "Leave the dashboard process out");
  enum_names(sub->add_option("--imu-source", o->source,
                             "The IMU processes' --source: quaternion (true orientation; the default, light on a "
                             "small machine) | raw (simulated gyro/acc/mag through the onboard filter)"),
             kImuSourceNames, name_in(kImuSourceNames, o->source));
  sub->add_option("--motion", o->motion, "The IMU processes' --motion (looped)")->capture_default_str();
  sub->add_option("--flat-kb-per-min", o->flat_kb_per_min,
                  "Growth below which RSS counts as flat (a 95 % upper bound below it: flat)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--grace", o->grace_s, "Seconds each group of processes gets to exit after SIGTERM before SIGKILL")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->callback([o, &exit_code] { exit_code = guarded("soak", [&] { return run_soak(*o); }); });
}

}  // namespace twistmocap::cli
