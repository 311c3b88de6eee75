#include "twistmocap/io/calibration_state.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "twistmocap/io/error.hpp"

namespace twistmocap::io {

namespace {

constexpr std::string_view kMagic = "twistmocap-calibration-state";
constexpr int kVersion = 1;
constexpr double kUnitTolerance = 1e-6;  // as SubjectFusion::restore_calibration

std::string_view start_name(std::optional<CalibrationStart> s) {
  if (!s) return "none";
  switch (*s) {
    case CalibrationStart::Auto: return "auto";
    case CalibrationStart::TPose: return "t_pose";
    case CalibrationStart::NPose: return "n_pose";
  }
  return "none";
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

template <class T>
T integer(std::string_view w, const std::string& where) {
  T v{};
  const auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
  if (ec != std::errc{} || p != w.data() + w.size())
    throw InputError(where, "'" + std::string(w) + "' is not an integer of the expected range");
  return v;
}

double real(std::string_view w, const std::string& where) {
  // std::from_chars for double is in libstdc++ 11+; strtod keeps to the C locale's "."
  const std::string s(w);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || s.empty() || !std::isfinite(v))
    throw InputError(where, "'" + s + "' is not a finite number");
  return v;
}

Eigen::Quaterniond unit_quaternion(const std::vector<std::string_view>& w, std::size_t at, const std::string& where) {
  const Eigen::Quaterniond q(real(w[at], where), real(w[at + 1], where), real(w[at + 2], where), real(w[at + 3], where));
  if (std::abs(q.norm() - 1.0) > kUnitTolerance)
    throw InputError(where, "quaternion of norm " + std::to_string(q.norm()) + " is not a unit rotation");
  return q;
}

}  // namespace

std::string format_calibration_state(const CalibrationState& s) {
  std::string out = std::string(kMagic) + " " + std::to_string(kVersion) + "\nsubject " + std::to_string(s.subject_id) +
                    "\nsource " + std::to_string(s.source_id) + "\nsequence " + std::to_string(s.sequence_number) +
                    "\nstamp_ns " + std::to_string(s.stamp_ns) + "\nstart " + std::string(start_name(s.start)) + "\n";
  char line[512];
  for (std::size_t k = 0; k < kSegmentCount; ++k) {
    const auto& c = s.calibration.segments[k];
    if (!c) continue;
    const auto& m = c->sensor_R_segment;
    const auto& h = c->world_R_earth;
    std::snprintf(line, sizeof line, "segment %zu %u %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", k,
                  static_cast<unsigned>(c->sensor), m.w(), m.x(), m.y(), m.z(), h.w(), h.x(), h.y(), h.z());
    out += line;
  }
  out += "end\n";
  return out;
}

CalibrationState parse_calibration_state(std::string_view text, const std::string& source) {
  CalibrationState s;
  std::set<std::string_view> seen;
  bool header = false, end = false, any_segment = false;
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size() && !end) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    const std::string where = source + ":" + std::to_string(line_no);
    const auto w = words(line.substr(0, line.find('#')));
    if (w.empty()) continue;
    if (!header) {
      if (w.size() != 2 || w[0] != kMagic) throw InputError(where, "not a twistmocap calibration state file");
      if (integer<int>(w[1], where) != kVersion) throw InputError(where, "unsupported version " + std::string(w[1]));
      header = true;
      continue;
    }
    const std::string_view key = w[0];
    if (key == "end") {
      end = true;
      continue;
    }
    if (key == "segment") {
      if (w.size() != 11) throw InputError(where, "a segment line has an index, a sensor id and 8 numbers");
      const auto k = integer<std::size_t>(w[1], where);
      if (k >= kSegmentCount) throw InputError(where, "segment index " + std::to_string(k) + " out of range");
      if (s.calibration.segments[k]) throw InputError(where, "segment " + std::to_string(k) + " given twice");
      SensorCalibration c;
      c.sensor = integer<SensorId>(w[2], where);
      c.sensor_R_segment = unit_quaternion(w, 3, where);
      c.world_R_earth = unit_quaternion(w, 7, where);
      s.calibration.segments[k] = c;
      any_segment = true;
      continue;
    }
    if (w.size() != 2) throw InputError(where, "'" + std::string(key) + "' takes one value");
    if (!seen.insert(key).second) throw InputError(where, "'" + std::string(key) + "' given twice");
    if (key == "subject") s.subject_id = integer<std::uint32_t>(w[1], where);
    else if (key == "source") s.source_id = integer<std::uint32_t>(w[1], where);
    else if (key == "sequence") s.sequence_number = integer<std::uint64_t>(w[1], where);
    else if (key == "stamp_ns") s.stamp_ns = integer<std::int64_t>(w[1], where);
    else if (key == "start") {
      if (w[1] == "auto") s.start = CalibrationStart::Auto;
      else if (w[1] == "t_pose") s.start = CalibrationStart::TPose;
      else if (w[1] == "n_pose") s.start = CalibrationStart::NPose;
      else if (w[1] != "none") throw InputError(where, "unknown start '" + std::string(w[1]) + "'");
    } else {
      throw InputError(where, "unknown field '" + std::string(key) + "'");
    }
  }
  if (!header) throw InputError(source, "empty file");
  for (std::string_view k : {"subject", "source", "sequence", "stamp_ns", "start"})
    if (!seen.contains(k)) throw InputError(source, "missing '" + std::string(k) + "'");
  if (!any_segment) throw InputError(source, "no calibrated segment");
  if (!end) throw InputError(source, "truncated: no 'end' line");
  return s;
}

std::filesystem::path calibration_state_path(const std::filesystem::path& dir, std::uint32_t subject_id) {
  return dir / ("subject_" + std::to_string(subject_id) + ".calibration");
}

void write_calibration_state(const std::filesystem::path& dir, const CalibrationState& state) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "cannot create the state directory: " + ec.message());
  const auto path = calibration_state_path(dir, state.subject_id);
  const auto temp = path.string() + ".tmp";
  const std::string text = format_calibration_state(state);
  // POSIX I/O for the fsync: after a power cut, the rename must not point at unwritten data.
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(temp, std::string("cannot write: ") + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(temp.c_str());
      throw InputError(temp, "cannot write: " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced || ::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(temp.c_str());
    throw InputError(path.string(), "cannot replace: " + why);
  }
}

void remove_calibration_state(const std::filesystem::path& dir, std::uint32_t subject_id) {
  std::error_code ec;
  std::filesystem::remove(calibration_state_path(dir, subject_id), ec);
  if (ec) throw InputError(calibration_state_path(dir, subject_id).string(), "cannot remove: " + ec.message());
}

LoadedCalibrationStates read_calibration_states(const std::filesystem::path& dir) {
  LoadedCalibrationStates out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("subject_") && name.ends_with(".calibration")) files.push_back(e.path());
  }
  if (ec) out.warnings.push_back(dir.string() + ": " + ec.message());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    try {
      std::ifstream in(f, std::ios::binary);
      if (!in) throw InputError(f.string(), "cannot read");
      std::stringstream buf;
      buf << in.rdbuf();
      CalibrationState s = parse_calibration_state(buf.str(), f.string());
      if (calibration_state_path(dir, s.subject_id).filename() != f.filename())
        throw InputError(f.string(), "holds subject " + std::to_string(s.subject_id) + ", not the one its name says");
      out.states.push_back(std::move(s));
    } catch (const InputError& e) {
      out.warnings.push_back(std::string(e.what()) + " (ignored)");
    }
  }
  std::sort(out.states.begin(), out.states.end(),
            [](const auto& a, const auto& b) { return a.subject_id < b.subject_id; });
  return out;
}

}  // namespace twistmocap::io
