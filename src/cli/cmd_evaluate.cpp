// twistmocap evaluate: agreement of an estimated skeleton stream with the ground truth, per angle,
// in the form of the paper's Table I (mean absolute difference, RMSE, correlation), plus n.

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "twistmocap/core/metrics/accuracy.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

namespace twistmocap::cli {
namespace {

struct EvaluateOptions {
  std::string truth;
  std::string estimate;
  std::string csv;
  std::string json;
  std::optional<double> skip_s;
  bool exclude_gimbal_lock = false;
  double gimbal_margin_deg = 0.0;
  bool quiet = false;
};

struct Row {
  const io::AngleColumn* column;
  AngleAccuracy acc;
};

// Difference wrapped to (−180°, 180°]: axial rotations near ±180° are not 360° apart.
double wrap_deg(double d) { return d - 360.0 * std::floor((d + 180.0) / 360.0); }

std::string num(double v, int decimals) {
  if (!std::isfinite(v)) return "nan";
  return fmt::format("{:.{}f}", v, decimals);
}

// A finite number, or null (JSON has no NaN).
nlohmann::json json_num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string kind_of(const io::AngleColumn& c) { return c.inter_segment ? "inter_segment" : "isb"; }

// The table as JSON (docs/accuracy.md): one object per angle, null for what cannot be computed.
std::string table_json(const EvaluateOptions& o, const std::vector<Row>& rows, std::size_t frames,
                       std::int64_t first_t_ns) {
  nlohmann::ordered_json angles = nlohmann::ordered_json::array();
  for (const auto& r : rows)
    angles.push_back({{"angle", r.column->name},
                      {"kind", kind_of(*r.column)},
                      {"joint", std::string(name(r.column->joint))},
                      {"n", r.acc.samples},
                      {"mean_abs_diff_deg", json_num(r.acc.mean_abs_diff_deg)},
                      {"rmse_deg", json_num(r.acc.rmse_deg)},
                      {"max_abs_diff_deg", json_num(r.acc.max_abs_diff_deg)},
                      {"correlation", json_num(r.acc.correlation)},
                      {"truth_range_deg", json_num(r.acc.truth_range_deg)}});
  const nlohmann::ordered_json j = {{"truth", o.truth},
                                    {"estimate", o.estimate},
                                    {"frames", frames},
                                    {"first_t_ns", first_t_ns},
                                    {"angles", std::move(angles)}};
  return j.dump(2) + "\n";
}

int run_evaluate(const EvaluateOptions& o) {
  const io::AngleTable truth = io::read_skeleton_angles(o.truth);
  const io::AngleTable est = io::read_skeleton_angles(o.estimate);
  const auto& cols = io::skeleton_angle_columns();

  // Frames used: estimate frames after both files' calibration phase (and after --skip-s).
  std::int64_t skip_until = std::numeric_limits<std::int64_t>::min();
  for (std::size_t i = 0; i < truth.t_ns.size(); ++i)
    if (truth.calibration_phase[i]) skip_until = std::max(skip_until, truth.t_ns[i]);
  for (std::size_t i = 0; i < est.t_ns.size(); ++i)
    if (est.calibration_phase[i]) skip_until = std::max(skip_until, est.t_ns[i]);
  if (o.skip_s) skip_until = truth.t_ns.front() + static_cast<std::int64_t>(std::llround(*o.skip_s * 1e9)) - 1;
  std::vector<std::size_t> used;
  std::vector<std::int64_t> at;
  for (std::size_t i = 0; i < est.t_ns.size(); ++i)
    if (est.t_ns[i] > skip_until) {
      used.push_back(i);
      at.push_back(est.t_ns[i]);
    }
  if (used.empty()) throw io::InputError(o.estimate, "no frame after the calibration phase to compare");

  // Truth → estimate stamps (exact when the stamps coincide; linear otherwise). Gimbal-lock flags
  // of the truth: from the nearest earlier truth frame.
  std::vector<std::size_t> truth_index(at.size(), 0);
  for (std::size_t k = 0, j = 0; k < at.size(); ++k) {
    while (j + 1 < truth.t_ns.size() && truth.t_ns[j + 1] <= at[k]) ++j;
    truth_index[k] = j;
  }
  std::vector<Row> rows;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const std::vector<double> t = resample(truth.t_ns, truth.values[c], at);
    std::vector<double> e(at.size());
    for (std::size_t k = 0; k < at.size(); ++k) {
      const double v = est.values[c][used[k]];
      e[k] = std::isfinite(t[k]) ? t[k] + wrap_deg(v - t[k]) : v;
      const bool ill_defined_component = !cols[c].inter_segment && cols[c].component != 1;
      if ((o.exclude_gimbal_lock || o.gimbal_margin_deg > 0.0) && ill_defined_component) {
        const std::size_t j = index(cols[c].joint);
        // Distance of the truth's middle angle from its singularity: shoulder (Y-X-Y) elevation
        // 0° or 180°, the Z-X-Y joints ±90°.
        const double middle = truth.values[j * 3 + 1][truth_index[k]];
        const double dist = cols[c].joint == JointId::LeftShoulder || cols[c].joint == JointId::RightShoulder
                                ? std::min(std::abs(middle), std::abs(180.0 - middle))
                                : 90.0 - std::abs(middle);
        if (est.gimbal_lock[j][used[k]] || truth.gimbal_lock[j][truth_index[k]] || dist < o.gimbal_margin_deg)
          e[k] = std::numeric_limits<double>::quiet_NaN();
      }
    }
    rows.push_back({&cols[c], compare_angles(t, e)});
  }

  if (!o.quiet) {
    fmt::print("truth {}, estimate {}: {} frames compared (after t = {:.3f} s)\n", o.truth, o.estimate, at.size(),
               static_cast<double>(at.front() - truth.t_ns.front()) * 1e-9);
    fmt::print("{:<40} {:>6} {:>9} {:>9} {:>8} {:>9}\n", "angle", "n", "MAD_deg", "RMSE_deg", "r", "range_deg");
    for (const auto& r : rows)
      fmt::print("{:<40} {:6} {:>9} {:>9} {:>8} {:>9}\n", r.column->name, r.acc.samples,
                 num(r.acc.mean_abs_diff_deg, 3), num(r.acc.rmse_deg, 3), num(r.acc.correlation, 4),
                 num(r.acc.truth_range_deg, 1));
  }
  if (!o.csv.empty()) {
    std::string s = "angle,kind,joint,n,mean_abs_diff_deg,rmse_deg,max_abs_diff_deg,correlation,truth_range_deg\n";
    for (const auto& r : rows) {
      s += r.column->name + "," + kind_of(*r.column) + "," +
           std::string(name(r.column->joint)) + "," + std::to_string(r.acc.samples);
      for (double v : {r.acc.mean_abs_diff_deg, r.acc.rmse_deg, r.acc.max_abs_diff_deg, r.acc.correlation,
                       r.acc.truth_range_deg})
        (s += ',', io::append_number(s, v));
      s += '\n';
    }
    io::write_text_file(o.csv, s);
  }
  if (!o.json.empty()) io::write_text_file(o.json, table_json(o, rows, at.size(), at.front()));
  return 0;
}

}  // namespace

void register_evaluate(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "Compare an estimated skeleton stream with the ground truth, per angle (each ISB angle and each\n"
      "inter-segment angle, both sides): mean absolute difference, RMSE, correlation and n, as in the\n"
      "paper's Table I. Frames are matched by stamp; the calibration phase (calibration_phase = 1 in\n"
      "either file) is skipped, or everything before --skip-s. docs/accuracy.md.");
  cmd->add_option("--truth", opt->truth, "ground-truth skeleton CSV (truth.csv of `simulate`)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--estimate", opt->estimate, "estimated skeleton CSV (output of `process`)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--csv", opt->csv, "also write the table as CSV");
  cmd->add_option("--json", opt->json, "also write the table as JSON");
  cmd->add_option("--skip-s", opt->skip_s,
                  "compare only frames at least this long after the truth's first frame [s] (instead of the "
                  "calibration_phase columns)");
  cmd->add_flag("--exclude-gimbal-lock", opt->exclude_gimbal_lock,
                "leave out the first and third ISB angle of a joint in frames where either file flags gimbal lock "
                "(e.g. shoulder plane of elevation with the arm down)");
  cmd->add_option("--gimbal-margin-deg", opt->gimbal_margin_deg,
                  "like --exclude-gimbal-lock, and also where the truth's middle angle is within this many degrees "
                  "of its singularity (shoulder elevation < margin; Z-X-Y middle angle beyond 90 - margin)")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", opt->quiet, "no table on stdout");
  cmd->callback([opt, &exit_code]() { exit_code = run_evaluate(*opt); });
}

}  // namespace twistmocap::cli
