#pragma once
// Each CLI command lives in its own cmd_<name>.cpp and registers itself on the app here.
// A command's callback stores its exit status in `exit_code` (0 ok, 1 runtime failure,
// 2 bad usage or bad input file) and reports errors as one line on stderr.

#include <CLI/CLI.hpp>

namespace twistmocap::cli {

void register_frame(CLI::App& app, int& exit_code);
void register_filter_eval(CLI::App& app, int& exit_code);
void register_simulate(CLI::App& app, int& exit_code);
void register_process(CLI::App& app, int& exit_code);
void register_evaluate(CLI::App& app, int& exit_code);
void register_imu(CLI::App& app, int& exit_code);
void register_fusion(CLI::App& app, int& exit_code);
void register_echo(CLI::App& app, int& exit_code);
void register_demo(CLI::App& app, int& exit_code);
void register_bench(CLI::App& app, int& exit_code);
void register_command(CLI::App& app, int& exit_code);
void register_urdf(CLI::App& app, int& exit_code);
void register_ros2_bridge(CLI::App& app, int& exit_code);
void register_export(CLI::App& app, int& exit_code);
void register_record(CLI::App& app, int& exit_code);
void register_replay(CLI::App& app, int& exit_code);
void register_recover(CLI::App& app, int& exit_code);
void register_dashboard(CLI::App& app, int& exit_code);
void register_discovery_server(CLI::App& app, int& exit_code);
void register_security(CLI::App& app, int& exit_code);
void register_soak(CLI::App& app, int& exit_code);

}  // namespace twistmocap::cli
