// Vendor IMU exports in (docs/file-formats.md, "Vendor recordings in"). Frames, checked on the
// shared samples (docs/real-data.md): Xsens MT Mat[r][c] is earth_R_sensor with r the row (the
// header lists it column by column), Xsens and APDM quaternions are earth_R_sensor; every
// earth frame here is z up (x magnetic north or east), so only an OpenSense table already in
// OpenSim's y-up ground needs turning.

#include "twistmocap/io/vendor_imu.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include <Eigen/Geometry>

#include "twistmocap/io/error.hpp"

namespace twistmocap::io {

namespace {

struct Line {
  std::string_view text;
  int number = 0;  ///< 1-based
};

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> out;
  int n = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) e = text.size();
    std::string_view l = text.substr(pos, e - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    out.push_back({l, ++n});
    pos = e + 1;
  }
  return out;
}

std::vector<std::string_view> split(std::string_view l, char delim) {
  std::vector<std::string_view> f;
  std::size_t pos = 0;
  while (true) {
    const std::size_t e = l.find(delim, pos);
    f.push_back(l.substr(pos, e == std::string_view::npos ? std::string_view::npos : e - pos));
    if (e == std::string_view::npos) break;
    pos = e + 1;
  }
  return f;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '"')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '"')) s.remove_suffix(1);
  return s;
}

std::string at(const std::string& source, int line) { return source + ":" + std::to_string(line); }

/// A number; nullopt for an empty field; NaN for "nan" (newer MT Manager exports write NaN for a
/// missing value); InputError for anything else that is not one.
std::optional<double> number(std::string_view field, const std::string& source, int line, std::string_view column) {
  field = trim(field);
  if (field.empty()) return std::nullopt;
  const char* b = field.data();
  const char* e = b + field.size();
  if (*b == '+') ++b;
  double v = 0.0;
  const auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e || std::isinf(v))
    throw InputError(at(source, line),
                     "column " + std::string(column) + ": '" + std::string(field) + "' is not a number");
  return v;
}

/// Column name → index of the header row.
class Columns {
 public:
  Columns(const std::vector<std::string_view>& header) {
    for (std::size_t i = 0; i < header.size(); ++i) idx_.emplace(std::string(trim(header[i])), i);
  }
  std::optional<std::size_t> find(const std::string& n) const {
    const auto it = idx_.find(n);
    if (it == idx_.end()) return std::nullopt;
    return it->second;
  }
  template <std::size_t N>
  std::optional<std::array<std::size_t, N>> all(const std::array<std::string, N>& names) const {
    std::array<std::size_t, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      const auto c = find(names[i]);
      if (!c) return std::nullopt;
      out[i] = *c;
    }
    return out;
  }
  std::size_t size() const { return idx_.size(); }

 private:
  std::map<std::string, std::size_t> idx_;
};

/// One data row: its fields and line, with typed access.
struct Row {
  std::vector<std::string_view> f;
  int line = 0;
  const std::string* source = nullptr;
  const std::vector<std::string>* names = nullptr;
  std::size_t* nan_sets = nullptr;  ///< counts column sets skipped for a NaN (may be null)

  std::optional<double> get(std::size_t c) const {
    if (c >= f.size()) return std::nullopt;
    return number(f[c], *source, line, c < names->size() ? (*names)[c] : std::to_string(c + 1));
  }
  /// A single finite value, or nullopt (empty or NaN).
  std::optional<double> get_finite(std::size_t c) const {
    const auto v = get(c);
    if (!v || std::isnan(*v)) return std::nullopt;
    return v;
  }
  /// All of the columns, or nullopt when all are empty or some are NaN (counted in nan_sets);
  /// some given and others empty is malformed.
  template <std::size_t N>
  std::optional<std::array<double, N>> get_all(const std::array<std::size_t, N>& cols) const {
    std::array<double, N> v{};
    std::size_t present = 0, nans = 0;
    for (std::size_t i = 0; i < N; ++i)
      if (const auto x = get(cols[i])) {
        v[i] = *x;
        ++(std::isnan(*x) ? nans : present);
      }
    if (present == N) return v;
    if (nans > 0 && present + nans == N) {
      if (nan_sets) ++*nan_sets;
      return std::nullopt;
    }
    if (present + nans != 0)
      throw InputError(at(*source, line), "only " + std::to_string(present) + " of the " + std::to_string(N) +
                                              " values of " + (*names)[cols[0]] + "… given (truncated row?)");
    return std::nullopt;
  }
};

/// Seconds → ns; InputError beyond ±100 years (a garbled stamp, not a time).
std::int64_t to_ns(double s, const std::string& source, int line) {
  if (!(std::abs(s) < 3.2e9)) throw InputError(at(source, line), "time " + std::to_string(s) + " s is out of range");
  return std::llround(s * 1e9);
}

Eigen::Quaterniond checked_quaternion(double w, double x, double y, double z, const std::string& source, int line) {
  Eigen::Quaterniond q(w, x, y, z);
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= 0.05))
    throw InputError(at(source, line), "quaternion (" + std::to_string(w) + ", " + std::to_string(x) + ", " +
                                           std::to_string(y) + ", " + std::to_string(z) + ") is not a rotation (norm " +
                                           std::to_string(n) + ")");
  return q.normalized();
}

// R = Rz(yaw) · Ry(pitch) · Rx(roll): Xsens' Euler angles (roll, pitch, yaw in degrees).
Eigen::Quaterniond from_xsens_euler(double roll_deg, double pitch_deg, double yaw_deg) {
  const double k = std::numbers::pi / 180.0;
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * k, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch_deg * k, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll_deg * k, Eigen::Vector3d::UnitX()));
}

/// Adds a stamp, unwrapping a counter that wraps at `wrap` (0: never wraps).
class Unwrapper {
 public:
  explicit Unwrapper(double wrap) : wrap_(wrap) {}
  double operator()(double raw) {
    if (prev_ && wrap_ > 0.0 && raw < *prev_ && *prev_ - raw > wrap_ / 2) offset_ += wrap_;
    prev_ = raw;
    return raw + offset_;
  }

 private:
  double wrap_;
  double offset_ = 0.0;
  std::optional<double> prev_;
};

/// Appends a sample when its stamp is after the last; a repeated stamp is dropped (counted), a
/// stamp going back is an error.
struct StampCheck {
  std::optional<std::int64_t> last;
  std::size_t repeated = 0;
  bool accept(std::int64_t t, const std::string& source, int line) {
    if (last && t == *last) {
      ++repeated;
      return false;
    }
    if (last && t < *last)
      throw InputError(at(source, line), "time goes back (" + std::to_string(t) + " ns after " +
                                             std::to_string(*last) + " ns)");
    last = t;
    return true;
  }
};

void check_has_samples(const VendorRecording& r, const std::string& source) {
  for (const auto& s : r.sensors)
    if ((s.orientation && !s.orientation->t_ns.empty()) || (s.raw && !s.raw->t_ns.empty())) return;
  throw InputError(source, std::string("no samples (") + std::string(name(r.format)) +
                               " file without orientation or Acc/Gyr data rows)");
}

// ------------------------------------------------------------------------------------------
// Xsens (MT Manager and DOT share the column names and the row layout)

struct XsensLayout {
  std::optional<std::size_t> packet_counter, sample_time_fine;
  std::optional<std::array<std::size_t, 3>> acc, gyr, mag, euler;
  std::optional<std::array<std::size_t, 4>> quat;
  std::optional<std::array<std::size_t, 9>> mat;  ///< Mat[r][c], r-major: (1,1), (1,2), …
};

XsensLayout xsens_layout(const Columns& c) {
  XsensLayout l;
  l.packet_counter = c.find("PacketCounter");
  l.sample_time_fine = c.find("SampleTimeFine");
  l.acc = c.all<3>({"Acc_X", "Acc_Y", "Acc_Z"});
  l.gyr = c.all<3>({"Gyr_X", "Gyr_Y", "Gyr_Z"});
  l.mag = c.all<3>({"Mag_X", "Mag_Y", "Mag_Z"});
  l.quat = c.all<4>({"Quat_q0", "Quat_q1", "Quat_q2", "Quat_q3"});
  if (!l.quat) l.quat = c.all<4>({"Quat_W", "Quat_X", "Quat_Y", "Quat_Z"});
  l.euler = c.all<3>({"Roll", "Pitch", "Yaw"});
  if (!l.euler) l.euler = c.all<3>({"Euler_X", "Euler_Y", "Euler_Z"});
  std::array<std::string, 9> m;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) m[r * 3 + k] = "Mat[" + std::to_string(r + 1) + "][" + std::to_string(k + 1) + "]";
  l.mat = c.all<9>(m);
  return l;
}

struct XsensTime {
  double tick_s = 1e-4;  ///< SampleTimeFine unit: MT 100 µs, DOT 1 µs
  double tick_wrap = 4294967296.0;
  double rate_hz = 0.0;
};

/// The data rows of an Xsens export into one sensor.
void read_xsens_rows(const std::vector<Line>& lines, std::size_t first, char delim, const std::vector<std::string>& names,
                     const XsensLayout& l, const XsensTime& time, const std::string& source, VendorSensor& sensor,
                     VendorRecording& rec) {
  if (!l.quat && !l.mat && !l.euler && !(l.acc && l.gyr))
    throw InputError(at(source, lines[first - 1].number),
                     "no orientation (Quat_*, Mat[r][c], Roll/Pitch/Yaw, Euler_*) and no Acc_*/Gyr_* columns");
  std::vector<Row> rows;
  std::size_t nan_sets = 0;
  bool stf_everywhere = l.sample_time_fine.has_value();
  bool pc_everywhere = l.packet_counter.has_value();
  for (std::size_t i = first; i < lines.size(); ++i) {
    if (trim(lines[i].text).empty()) continue;
    Row r{split(lines[i].text, delim), lines[i].number, &source, &names, &nan_sets};
    if (stf_everywhere && !r.get_finite(*l.sample_time_fine)) stf_everywhere = false;
    if (pc_everywhere && !r.get_finite(*l.packet_counter)) pc_everywhere = false;
    rows.push_back(std::move(r));
  }
  // SampleTimeFine when every row has it (the device clock, shared by synced sensors); else the
  // PacketCounter (16 bit) at the header's rate; else the row index at that rate.
  std::vector<std::int64_t> t(rows.size());
  std::vector<double> counter;  // PacketCounter, unwrapped (16 bit)
  if (pc_everywhere) {
    Unwrapper u(65536.0);
    std::size_t missing = 0;
    for (const auto& r : rows) {
      const double n = u(*r.get(*l.packet_counter));
      if (!(std::abs(n) < 1e12)) throw InputError(at(source, r.line), "PacketCounter out of range");
      if (!counter.empty() && n > counter.back() + 1) missing += static_cast<std::size_t>(n - counter.back() - 1);
      counter.push_back(n);
    }
    if (missing > 0) rec.notes.push_back(sensor.name + ": " + std::to_string(missing) + " packets missing (PacketCounter gaps)");
  }
  if (stf_everywhere) {
    Unwrapper u(time.tick_wrap);
    for (std::size_t i = 0; i < rows.size(); ++i)
      t[i] = to_ns(u(*rows[i].get(*l.sample_time_fine)) * time.tick_s, source, rows[i].line);
    rec.time_source = "SampleTimeFine (" + std::string(time.tick_s == 1e-4 ? "10 kHz ticks" : "µs") + ", wraps at 2^32)";
  } else if (time.rate_hz > 0.0) {
    for (std::size_t i = 0; i < rows.size(); ++i)
      t[i] = to_ns((pc_everywhere ? counter[i] : static_cast<double>(i)) / time.rate_hz, source, rows[i].line);
    rec.time_source = pc_everywhere ? "PacketCounter / update rate (" + std::to_string(time.rate_hz) + " Hz)" +
                                          (l.sample_time_fine ? ": SampleTimeFine is empty" : "")
                                    : "row index / update rate (no SampleTimeFine or PacketCounter)";
  } else {
    throw InputError(source, "no time: neither SampleTimeFine in every row nor an update rate in the header");
  }

  QuaternionStream q;
  RawStream raw;
  StampCheck qc, rc;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::optional<Eigen::Quaterniond> o;
    if (l.quat) {
      if (const auto v = r.get_all(*l.quat)) o = checked_quaternion((*v)[0], (*v)[1], (*v)[2], (*v)[3], source, r.line);
    } else if (l.mat) {
      if (const auto v = r.get_all(*l.mat)) {
        Eigen::Matrix3d m;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) m(a, b) = (*v)[static_cast<std::size_t>(a * 3 + b)];
        const double err = (m.transpose() * m - Eigen::Matrix3d::Identity()).norm();
        if (!(err <= 0.05) || m.determinant() < 0.0)
          throw InputError(at(source, r.line), "Mat[r][c] is not a rotation matrix (|MᵀM − I| = " + std::to_string(err) + ")");
        o = Eigen::Quaterniond(m).normalized();
      }
    } else if (l.euler) {
      if (const auto v = r.get_all(*l.euler)) o = from_xsens_euler((*v)[0], (*v)[1], (*v)[2]);
    }
    if (o && qc.accept(t[i], source, r.line)) {
      q.t_ns.push_back(t[i]);
      q.earth_R_sensor.push_back(*o);
    }
    if (l.acc && l.gyr) {
      const auto a = r.get_all(*l.acc);
      const auto g = r.get_all(*l.gyr);
      if (a && g && rc.accept(t[i], source, r.line)) {
        MargSample s;
        s.acc_m_s2 = Eigen::Vector3d((*a)[0], (*a)[1], (*a)[2]);
        s.gyr_rad_s = Eigen::Vector3d((*g)[0], (*g)[1], (*g)[2]);
        if (l.mag)
          if (const auto m = r.get_all(*l.mag)) s.mag_uT = Eigen::Vector3d((*m)[0], (*m)[1], (*m)[2]);
        raw.t_ns.push_back(t[i]);
        raw.samples.push_back(s);
      }
    }
  }
  if (nan_sets > 0)
    rec.notes.push_back(sensor.name + ": " + std::to_string(nan_sets) + " NaN values (orientation or Acc/Gyr/Mag) skipped");
  if (qc.repeated + rc.repeated > 0)
    rec.notes.push_back(sensor.name + ": " + std::to_string(std::max(qc.repeated, rc.repeated)) +
                        " rows with a repeated stamp dropped");
  if (!q.t_ns.empty()) sensor.orientation = std::move(q);
  if (!raw.t_ns.empty()) sensor.raw = std::move(raw);
}

std::vector<std::string> names_of(const std::vector<std::string_view>& header) {
  std::vector<std::string> n;
  for (auto h : header) n.emplace_back(trim(h));
  return n;
}

/// The column header at lines[h] and the rows after it, as sensor `s` of `rec` (SampleTimeFine
/// in units of tick_s). Returns the columns.
Columns read_xsens_table(const std::vector<Line>& lines, std::size_t h, char delim, double tick_s, const std::string& source,
                         VendorSensor s, VendorRecording& rec) {
  const auto header = split(lines[h].text, delim);
  const Columns cols(header);
  read_xsens_rows(lines, h + 1, delim, names_of(header), xsens_layout(cols), XsensTime{tick_s, 4294967296.0, rec.rate_hz},
                  source, s, rec);
  rec.sensors.push_back(std::move(s));
  check_has_samples(rec, source);
  return cols;
}

std::string file_stem(const std::string& source) { return std::filesystem::path(source).stem().string(); }

/// "…_00B421AF" → "00B421AF" (MT Manager names exports <prefix>_<device id>.txt); else the stem.
std::string xsens_device_id(const std::string& source) {
  const std::string stem = file_stem(source);
  const auto p = stem.rfind('_');
  return p == std::string::npos ? stem : stem.substr(p + 1);
}

// Header value after a "Key:" prefix ("// Update Rate: 100.0Hz", "OutputRate:,60Hz").
std::optional<double> leading_number(std::string_view s) {
  s = trim(s);
  while (!s.empty() && (s.front() == ',' || s.front() == ':' || s.front() == ' ')) s.remove_prefix(1);
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p == s.data() || !(v > 0.0)) return std::nullopt;
  return v;
}

bool starts_with_ci(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(prefix[i]))) return false;
  return true;
}

}  // namespace

std::string_view name(VendorFormat f) {
  switch (f) {
    case VendorFormat::XsensMt: return "Xsens MT Manager";
    case VendorFormat::XsensDot: return "Xsens DOT";
    case VendorFormat::Apdm: return "APDM Opal CSV";
    case VendorFormat::OpenSenseSto: return "OpenSense .sto";
  }
  return "?";
}

std::optional<VendorFormat> detect_vendor_format(std::string_view text) {
  const auto lines = split_lines(text.substr(0, std::min<std::size_t>(text.size(), 64 * 1024)));
  for (std::size_t i = 0; i < lines.size() && i < 40; ++i) {
    const std::string_view l = lines[i].text;
    if (l.starts_with("//")) return VendorFormat::XsensMt;
    if (l == "endheader" || starts_with_ci(l, "DataType=") || starts_with_ci(l, "OpenSimVersion=")) return VendorFormat::OpenSenseSto;
    if (l.find("/Acceleration/X") != std::string_view::npos || l.find("/Orientation/Scalar") != std::string_view::npos ||
        starts_with_ci(l, "Test Name:,"))
      return VendorFormat::Apdm;
    if (l.starts_with("sep=") || starts_with_ci(l, "DeviceTag:")) return VendorFormat::XsensDot;
    if (l.starts_with("PacketCounter")) return l.find('\t') != std::string_view::npos ? VendorFormat::XsensMt : VendorFormat::XsensDot;
  }
  return std::nullopt;
}

VendorRecording parse_xsens_mt(std::string_view text, const std::string& source) {
  VendorRecording rec;
  rec.format = VendorFormat::XsensMt;
  const auto lines = split_lines(text);
  std::size_t i = 0;
  for (; i < lines.size() && (lines[i].text.starts_with("//") || trim(lines[i].text).empty()); ++i) {
    const std::string_view l = lines[i].text;
    if (const auto p = l.find("Update Rate:"); p != std::string_view::npos)
      if (const auto v = leading_number(l.substr(p + 12))) rec.rate_hz = *v;
  }
  if (i >= lines.size()) throw InputError(source, "no column header after the '//' lines");
  const std::string_view h = lines[i].text;
  // MT Manager exports tab-separated by default; semicolon, comma or space when so configured.
  char delim = ' ';
  for (const char d : {'\t', ';', ','})
    if (h.find(d) != std::string_view::npos) {
      delim = d;
      break;
    }
  VendorSensor s;
  s.name = xsens_device_id(source);
  s.file = source;
  read_xsens_table(lines, i, delim, 1e-4, source, std::move(s), rec);
  return rec;
}

VendorRecording parse_xsens_dot(std::string_view text, const std::string& source) {
  VendorRecording rec;
  rec.format = VendorFormat::XsensDot;
  const auto lines = split_lines(text);
  VendorSensor s;
  s.file = source;
  std::size_t i = 0;
  for (; i < lines.size() && !trim(lines[i].text).starts_with("PacketCounter"); ++i) {
    const std::string_view l = lines[i].text;
    if (starts_with_ci(l, "DeviceTag:")) s.name = std::string(trim(split(l, ',').back()));
    if (starts_with_ci(l, "OutputRate:"))
      if (const auto v = leading_number(l.substr(11))) rec.rate_hz = *v;
  }
  if (i >= lines.size()) throw InputError(source, "no column header (a line starting with PacketCounter)");
  if (s.name.empty()) s.name = file_stem(source);
  // DOT's SampleTimeFine counts microseconds (16667 per sample at 60 Hz).
  const Columns cols = read_xsens_table(lines, i, ',', 1e-6, source, std::move(s), rec);
  if (cols.find("FreeAcc_X")) rec.notes.push_back("FreeAcc_* (earth-frame acceleration without gravity) not used");
  return rec;
}

VendorRecording parse_apdm_csv(std::string_view text, const std::string& source) {
  VendorRecording rec;
  rec.format = VendorFormat::Apdm;
  const auto lines = split_lines(text);
  std::size_t i = 0;
  for (; i < lines.size(); ++i) {
    const std::string_view l = lines[i].text;
    if (starts_with_ci(l, "Sample Rate:,"))
      if (const auto v = leading_number(l.substr(13))) rec.rate_hz = *v;
    if (l.find("/Acceleration/X") != std::string_view::npos || l.find("/Orientation/Scalar") != std::string_view::npos) break;
  }
  if (i >= lines.size()) throw InputError(source, "no column header (Time,<sensor>/Acceleration/X,…)");
  const auto header = split(lines[i].text, ',');
  const auto names = names_of(header);
  const Columns cols(header);
  const auto time_col = cols.find("Time");
  if (!time_col) throw InputError(at(source, lines[i].number), "no 'Time' column");
  // Sensors in the order of their first column.
  std::vector<std::string> labels;
  for (const auto& n : names)
    if (const auto p = n.find('/'); p != std::string::npos && std::find(labels.begin(), labels.end(), n.substr(0, p)) == labels.end())
      labels.push_back(n.substr(0, p));
  struct Layout {
    std::optional<std::array<std::size_t, 3>> acc, gyr, mag;
    std::optional<std::array<std::size_t, 4>> quat;
    QuaternionStream q;
    RawStream raw;
    StampCheck qc, rc;
  };
  std::vector<Layout> ls(labels.size());
  for (std::size_t k = 0; k < labels.size(); ++k) {
    const std::string& p = labels[k];
    ls[k].acc = cols.all<3>({p + "/Acceleration/X", p + "/Acceleration/Y", p + "/Acceleration/Z"});
    ls[k].gyr = cols.all<3>({p + "/Angular Velocity/X", p + "/Angular Velocity/Y", p + "/Angular Velocity/Z"});
    ls[k].mag = cols.all<3>({p + "/Magnetic Field/X", p + "/Magnetic Field/Y", p + "/Magnetic Field/Z"});
    ls[k].quat = cols.all<4>({p + "/Orientation/Scalar", p + "/Orientation/X", p + "/Orientation/Y", p + "/Orientation/Z"});
  }
  std::size_t j = i + 1;
  std::size_t nan_sets = 0;
  // The units row (s,m/s^2,…) follows the header.
  if (j < lines.size() && starts_with_ci(trim(lines[j].text), "s,")) ++j;
  for (; j < lines.size(); ++j) {
    if (trim(lines[j].text).empty()) continue;
    const Row r{split(lines[j].text, ','), lines[j].number, &source, &names, &nan_sets};
    const auto time = r.get(*time_col);
    if (!time) throw InputError(at(source, r.line), "empty Time");
    const std::int64_t t = to_ns(*time, source, r.line);
    for (auto& L : ls) {
      if (L.quat)
        if (const auto v = r.get_all(*L.quat); v && L.qc.accept(t, source, r.line)) {
          L.q.t_ns.push_back(t);
          L.q.earth_R_sensor.push_back(checked_quaternion((*v)[0], (*v)[1], (*v)[2], (*v)[3], source, r.line));
        }
      if (L.acc && L.gyr) {
        const auto a = r.get_all(*L.acc);
        const auto g = r.get_all(*L.gyr);
        if (a && g && L.rc.accept(t, source, r.line)) {
          MargSample s;
          s.acc_m_s2 = Eigen::Vector3d((*a)[0], (*a)[1], (*a)[2]);
          s.gyr_rad_s = Eigen::Vector3d((*g)[0], (*g)[1], (*g)[2]);
          if (L.mag)
            if (const auto m = r.get_all(*L.mag)) s.mag_uT = Eigen::Vector3d((*m)[0], (*m)[1], (*m)[2]);
          L.raw.t_ns.push_back(t);
          L.raw.samples.push_back(s);
        }
      }
    }
  }
  rec.time_source = "Time column (s)";
  if (nan_sets > 0) rec.notes.push_back(std::to_string(nan_sets) + " NaN values (orientation or Acc/Gyr/Mag) skipped");
  for (std::size_t k = 0; k < labels.size(); ++k) {
    VendorSensor s;
    s.name = labels[k];
    s.file = source;
    if (!ls[k].q.t_ns.empty()) s.orientation = std::move(ls[k].q);
    if (!ls[k].raw.t_ns.empty()) s.raw = std::move(ls[k].raw);
    if (s.orientation || s.raw) rec.sensors.push_back(std::move(s));
  }
  check_has_samples(rec, source);
  return rec;
}

VendorRecording parse_opensense_sto(std::string_view text, const std::string& source, StoFrame frame) {
  VendorRecording rec;
  rec.format = VendorFormat::OpenSenseSto;
  const auto lines = split_lines(text);
  std::size_t i = 0;
  for (; i < lines.size() && trim(lines[i].text) != "endheader"; ++i) {
    const std::string_view l = trim(lines[i].text);
    if (starts_with_ci(l, "DataRate="))
      if (const auto v = leading_number(l.substr(9))) rec.rate_hz = *v;
    if (starts_with_ci(l, "DataType=") && trim(l.substr(9)) != "Quaternion")
      throw InputError(at(source, lines[i].number),
                       "DataType=" + std::string(trim(l.substr(9))) + ": not an orientation table (DataType=Quaternion)");
  }
  if (i + 1 >= lines.size()) throw InputError(source, "no 'endheader' line followed by a column header");
  const auto header = split(lines[i + 1].text, '\t');
  const auto names = names_of(header);
  if (names.empty() || names[0] != "time")
    throw InputError(at(source, lines[i + 1].number), "the column header must start with 'time'");
  std::vector<QuaternionStream> q(names.size());
  StampCheck check;
  std::size_t nan_cells = 0;
  // OpenSim ground (y up) → ours (z up): v_ours = Rx(+90°) · v_opensim.
  const Eigen::Quaterniond turn = frame == StoFrame::YUp
                                      ? Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()))
                                      : Eigen::Quaterniond::Identity();
  for (std::size_t j = i + 2; j < lines.size(); ++j) {
    if (trim(lines[j].text).empty()) continue;
    const auto f = split(lines[j].text, '\t');
    const int line = lines[j].number;
    if (f.size() < names.size())
      throw InputError(at(source, line), std::to_string(f.size()) + " fields, the header has " +
                                             std::to_string(names.size()) + " (truncated row?)");
    const auto time = number(f[0], source, line, "time");
    if (!time) throw InputError(at(source, line), "empty time");
    const std::int64_t t = to_ns(*time, source, line);
    if (!check.accept(t, source, line)) continue;
    for (std::size_t c = 1; c < names.size(); ++c) {
      const auto parts = split(f[c], ',');
      if (parts.size() != 4)
        throw InputError(at(source, line), "column " + names[c] + ": '" + std::string(f[c]) +
                                               "' is not a quaternion w,x,y,z");
      std::array<double, 4> v{};
      for (std::size_t k = 0; k < 4; ++k) {
        const auto x = number(parts[k], source, line, names[c]);
        if (!x) throw InputError(at(source, line), "column " + names[c] + ": empty quaternion component");
        v[k] = *x;
      }
      if (std::isnan(v[0] + v[1] + v[2] + v[3])) {  // a sample the sensor did not deliver
        ++nan_cells;
        continue;
      }
      q[c].t_ns.push_back(t);
      q[c].earth_R_sensor.push_back(turn * checked_quaternion(v[0], v[1], v[2], v[3], source, line));
    }
  }
  rec.time_source = "time column (s)";
  if (nan_cells > 0) rec.notes.push_back(std::to_string(nan_cells) + " NaN quaternions skipped");
  for (std::size_t c = 1; c < names.size(); ++c) {
    if (q[c].t_ns.empty()) continue;
    VendorSensor s;
    s.name = names[c];
    s.file = source;
    s.orientation = std::move(q[c]);
    rec.sensors.push_back(std::move(s));
  }
  check_has_samples(rec, source);
  return rec;
}

VendorRecording parse_vendor(std::string_view text, const std::string& source, const VendorReadOptions& options) {
  const auto f = detect_vendor_format(text);
  if (!f) throw InputError(source, "not a vendor IMU export this program reads (Xsens MT/DOT, APDM CSV, OpenSense .sto)");
  switch (*f) {
    case VendorFormat::XsensMt: return parse_xsens_mt(text, source);
    case VendorFormat::XsensDot: return parse_xsens_dot(text, source);
    case VendorFormat::Apdm: return parse_apdm_csv(text, source);
    case VendorFormat::OpenSenseSto: return parse_opensense_sto(text, source, options.sto_frame);
  }
  throw InputError(source, "unknown format");
}

namespace {
std::string read_all(const std::string& path, std::size_t limit = std::string::npos) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file for reading");
  if (limit == std::string::npos) {
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::string s(limit, '\0');
  in.read(s.data(), static_cast<std::streamsize>(limit));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}
}  // namespace

VendorRecording read_vendor_file(const std::string& path, const VendorReadOptions& options) {
  return parse_vendor(read_all(path), path, options);
}

std::optional<VendorFormat> detect_vendor_file(const std::string& path) {
  return detect_vendor_format(read_all(path, 16 * 1024));
}

}  // namespace twistmocap::io
