// twistmocap filter-eval: run our orientation filters on BROAD trials and print total / heading /
// inclination RMSE (BROAD's definitions, movement phases only) next to the published Madgwick and
// Mahony results of the BROAD authors (results_*_average_rmse.json beside the trial files).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "twistmocap/core/filters/complementary_filter.hpp"
#include "twistmocap/core/filters/madgwick_filter.hpp"
#include "twistmocap/core/filters/orientation_error.hpp"
#include "twistmocap/io/broad_hdf5.hpp"
#include "twistmocap/io/error.hpp"

namespace twistmocap::cli {
namespace {

// ---- a tiny, targeted JSON reader: enough to pick numbers out of BROAD's result files ----

// Position just after the value that starts at i (object, array, string or scalar).
std::size_t skip_value(const std::string& s, std::size_t i) {
  if (i >= s.size()) return s.size();
  if (s[i] == '{' || s[i] == '[') {
    int depth = 0;
    bool in_str = false;
    for (; i < s.size(); ++i) {
      const char c = s[i];
      if (in_str) {
        if (c == '\\') ++i;
        else if (c == '"') in_str = false;
      } else if (c == '"') {
        in_str = true;
      } else if (c == '{' || c == '[') {
        ++depth;
      } else if (c == '}' || c == ']') {
        if (--depth == 0) return i + 1;
      }
    }
    return s.size();
  }
  if (s[i] == '"') {
    for (++i; i < s.size(); ++i) {
      if (s[i] == '\\') ++i;
      else if (s[i] == '"') return i + 1;
    }
    return s.size();
  }
  while (i < s.size() && s[i] != ',' && s[i] != '}' && s[i] != ']') ++i;
  return i;
}

// The value of member `key` of the object occupying s[begin, end): [value begin, value end), or nullopt.
std::optional<std::pair<std::size_t, std::size_t>> member(const std::string& s, std::size_t begin, std::size_t end,
                                                          const std::string& key) {
  std::size_t i = s.find('{', begin);
  if (i == std::string::npos || i >= end) return std::nullopt;
  ++i;
  while (i < end) {
    while (i < end && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == ',')) ++i;
    if (i >= end || s[i] != '"') return std::nullopt;
    const std::size_t kend = skip_value(s, i);
    const std::string k = s.substr(i + 1, kend - i - 2);
    i = s.find(':', kend);
    if (i == std::string::npos || i >= end) return std::nullopt;
    ++i;
    while (i < end && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const std::size_t vend = skip_value(s, i);
    if (k == key) return std::pair{i, vend};
    i = vend;
  }
  return std::nullopt;
}

std::optional<double> number_at(const std::string& s, const std::vector<std::string>& path) {
  std::size_t b = 0, e = s.size();
  for (const auto& k : path) {
    const auto m = member(s, b, e, k);
    if (!m) return std::nullopt;
    b = m->first;
    e = m->second;
  }
  try {
    return std::stod(s.substr(b, e - b));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

struct Published {
  std::string name;    // "Madgwick β=0.12"
  std::optional<OrientationRmse> rmse;
};

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::optional<OrientationRmse> published_rmse(const std::string& json, const std::string& trial) {
  OrientationRmse r;
  const auto t = number_at(json, {"trials", trial, "tagp_parameters", "total_rmse_deg"});
  const auto h = number_at(json, {"trials", trial, "tagp_parameters", "heading_rmse_deg"});
  const auto i = number_at(json, {"trials", trial, "tagp_parameters", "inclination_rmse_deg"});
  if (!t || !h || !i) return std::nullopt;
  r.total_deg = *t;
  r.heading_deg = *h;
  r.inclination_deg = *i;
  return r;
}

// ---- running the filters ----

// BROAD's example code starts its filters from the first sample with this construction (z = acc,
// x = (z × −m) × z, y = z × x, taken as the filter's quaternion) and runs Madgwick in its native
// north-west-up frame, then maps to ENU. Reimplemented here only to reproduce the published setup.
Eigen::Quaterniond broad_initial_quaternion(const Eigen::Vector3d& acc, const Eigen::Vector3d& mag) {
  const Eigen::Vector3d z = acc;
  const Eigen::Vector3d x = z.cross(-mag).cross(z);
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x.normalized(), y.normalized(), z.normalized();
  return Eigen::Quaterniond(R).normalized();
}

template <class Filter>
std::vector<Eigen::Quaterniond> run_filter(Filter& f, const io::BroadTrial& t) {
  const double dt = 1.0 / t.sampling_rate_hz;
  std::vector<Eigen::Quaterniond> q(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    MargSample s;
    s.gyr_rad_s = t.gyr_rad_s[i];
    s.acc_m_s2 = t.acc_m_s2[i];
    s.mag_uT = t.mag_uT[i];
    q[i] = f.update(s, dt).earth_R_sensor;
  }
  return q;
}

struct Row {
  std::string name;
  OrientationRmse rmse;
  bool ours = true;
};

void print_table(const std::string& trial, const io::BroadTrial& t, std::size_t evaluated, const std::vector<Row>& rows) {
  std::printf("trial %s: %zu samples at %.3f Hz, %zu evaluated (movement, optical truth present)\n", trial.c_str(),
              t.size(), t.sampling_rate_hz, evaluated);
  std::printf("  %-52s %9s %9s %12s\n", "filter", "total°", "heading°", "inclination°");
  for (const auto& r : rows) {
    std::printf("  %-52s %9.3f %9.3f %12.3f\n", r.name.c_str(), r.rmse.total_deg, r.rmse.heading_deg,
                r.rmse.inclination_deg);
  }
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

}  // namespace

void register_filter_eval(CLI::App& app, int& exit_code) {
  struct Options {
    std::vector<std::string> files;
    std::string filter = "both";
    std::string json_out;
    std::string results_dir;
    double beta = -1.0;
    bool with_6d = false;
  };
  auto opt = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "filter-eval",
      "Evaluate the orientation filters on BROAD trials (HDF5): total/heading/inclination RMSE in degrees over the\n"
      "movement phases, computed as the BROAD authors do, next to their published Madgwick and Mahony results\n"
      "(read from results_madgwick_average_rmse.json / results_mahony_average_rmse.json).");
  sub->add_option("--broad", opt->files, "BROAD trial file(s), .hdf5 (repeat the option for several)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--filter", opt->filter, "which of our filters: tian | madgwick | both")
      ->check(CLI::IsMember({"tian", "madgwick", "both"}))
      ->capture_default_str();
  sub->add_option("--json", opt->json_out, "also write the results as JSON to this file");
  sub->add_option("--results-dir", opt->results_dir,
                  "directory of the published results_*_average_rmse.json (default: beside each trial file)");
  sub->add_option("--beta", opt->beta, "β of our Madgwick filter (default: MadgwickParams default, 0.1)");
  sub->add_flag("--with-6d", opt->with_6d,
                "also run our filters without magnetometer (6D; their heading is free, so only inclination compares)");
  sub->callback([opt, &exit_code] {
    std::ostringstream js;
    js << "{\n  \"trials\": [";
    bool first_trial = true;
    for (const auto& file : opt->files) {
      const io::BroadTrial t = io::read_broad_trial(file);
      const std::filesystem::path fp(file);
      const std::string trial = fp.stem().string();
      const std::filesystem::path dir = opt->results_dir.empty() ? fp.parent_path() : std::filesystem::path(opt->results_dir);
      const std::string mj = read_text(dir / "results_madgwick_average_rmse.json");
      const std::string hj = read_text(dir / "results_mahony_average_rmse.json");

      std::vector<Row> rows;
      std::size_t evaluated = 0;
      auto add = [&](const std::string& name, const std::vector<Eigen::Quaterniond>& q) {
        const OrientationRmse r = orientation_rmse(q, t.opt_quat, t.movement);
        evaluated = r.samples;
        rows.push_back({name, r, true});
      };
      const bool tian = opt->filter != "madgwick";
      const bool madg = opt->filter != "tian";
      if (tian) {
        ComplementaryFilter f{ComplementaryParams{}};
        add("ours: adaptive-gain complementary (Tian), 9D", run_filter(f, t));
      }
      if (tian && opt->with_6d) {
        ComplementaryParams p;
        p.use_magnetometer = false;
        ComplementaryFilter f(p);
        add("ours: adaptive-gain complementary (Tian), 6D", run_filter(f, t));
      }
      if (madg) {
        MadgwickParams p;
        if (opt->beta > 0.0) p.beta = opt->beta;
        MadgwickFilter f(p);
        char name[96];
        std::snprintf(name, sizeof name, "ours: Madgwick beta=%.3g + bias/rejection, 9D", p.beta);
        add(name, run_filter(f, t));
        if (opt->with_6d) {
          p.use_magnetometer = false;
          MadgwickFilter f6(p);
          std::snprintf(name, sizeof name, "ours: Madgwick beta=%.3g + bias/rejection, 6D", p.beta);
          add(name, run_filter(f6, t));
        }
        // The published setup: plain Madgwick with the authors' common β, no extras — checks our pipeline.
        const double beta_pub = number_at(mj, {"tagp_parameters", "beta"}).value_or(0.12);
        MadgwickParams plain;
        plain.beta = beta_pub;
        plain.rest.enabled = false;
        plain.mag.enabled = false;
        plain.reject_acc = false;
        plain.earth_frame = EarthFrame::Nwu;
        plain.mag_reference_scale = 0.5;
        plain.init_from_first_sample = false;
        MadgwickFilter g(plain);
        MadgwickState st;
        st.earth_R_sensor = broad_initial_quaternion(t.acc_m_s2.front(), t.mag_uT.front());
        st.initialized = true;
        g.set_state(st);
        std::vector<Eigen::Quaterniond> q = run_filter(g, t);
        const Eigen::Quaterniond enu_R_nwu(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
        for (auto& x : q) x = enu_R_nwu * x;
        std::snprintf(name, sizeof name, "ours: Madgwick beta=%.3g plain (published setup)", beta_pub);
        add(name, q);
      }
      if (const auto r = published_rmse(mj, trial)) {
        const double b = number_at(mj, {"tagp_parameters", "beta"}).value_or(std::nan(""));
        char name[96];
        std::snprintf(name, sizeof name, "published: Madgwick beta=%.3g (BROAD, TAGP)", b);
        rows.push_back({name, *r, false});
      }
      if (const auto r = published_rmse(hj, trial)) {
        const double kp = number_at(hj, {"tagp_parameters", "Kp"}).value_or(std::nan(""));
        const double ki = number_at(hj, {"tagp_parameters", "Ki"}).value_or(std::nan(""));
        char name[96];
        std::snprintf(name, sizeof name, "published: Mahony Kp=%.3g Ki=%.3g (BROAD, TAGP)", kp, ki);
        rows.push_back({name, *r, false});
      }
      if (mj.empty() && hj.empty()) {
        std::cerr << "twistmocap filter-eval: note: no published results found in " << dir.string() << "\n";
      } else if (!published_rmse(mj, trial) && !published_rmse(hj, trial)) {
        std::cerr << "twistmocap filter-eval: note: the published results have no trial named " << trial << "\n";
      }
      print_table(trial, t, evaluated, rows);
      js << (first_trial ? "\n" : ",\n") << "    {\"trial\": \"" << json_escape(trial) << "\", \"samples\": " << t.size()
         << ", \"evaluated\": " << evaluated << ", \"results\": [";
      first_trial = false;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "\"total_rmse_deg\": %.6f, \"heading_rmse_deg\": %.6f, \"inclination_rmse_deg\": %.6f",
                      rows[i].rmse.total_deg, rows[i].rmse.heading_deg, rows[i].rmse.inclination_deg);
        js << (i ? ",\n" : "\n") << "      {\"filter\": \"" << json_escape(rows[i].name) << "\", \"ours\": "
           << (rows[i].ours ? "true" : "false") << ", " << buf << "}";
      }
      js << "\n    ]}";
    }
    js << "\n  ]\n}\n";
    if (!opt->json_out.empty()) {
      std::ofstream out(opt->json_out);
      if (!out || !(out << js.str())) {
        std::cerr << "twistmocap filter-eval: cannot write " << opt->json_out << "\n";
        exit_code = 1;
        return;
      }
    }
    exit_code = 0;
  });
}

}  // namespace twistmocap::cli
