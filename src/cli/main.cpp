// twistmocap <command>: thin main — parse options, run one command, map errors to exit codes.

#include <exception>
#include <iostream>

#include "commands.hpp"
#include "twistmocap/io/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"twistmocap — wearable inertial motion capture over DDS\n"
               "(twists and the product of exponentials; clinical joint angles)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "twistmocap 0.1.0");
  int exit_code = 0;
  twistmocap::cli::register_frame(app, exit_code);
  twistmocap::cli::register_filter_eval(app, exit_code);
  twistmocap::cli::register_simulate(app, exit_code);
  twistmocap::cli::register_process(app, exit_code);
  twistmocap::cli::register_evaluate(app, exit_code);
  twistmocap::cli::register_imu(app, exit_code);
  twistmocap::cli::register_fusion(app, exit_code);
  twistmocap::cli::register_echo(app, exit_code);
  twistmocap::cli::register_demo(app, exit_code);
  twistmocap::cli::register_bench(app, exit_code);
  twistmocap::cli::register_command(app, exit_code);
  twistmocap::cli::register_urdf(app, exit_code);
  twistmocap::cli::register_ros2_bridge(app, exit_code);
  twistmocap::cli::register_export(app, exit_code);
  twistmocap::cli::register_record(app, exit_code);
  twistmocap::cli::register_replay(app, exit_code);
  twistmocap::cli::register_recover(app, exit_code);
  twistmocap::cli::register_dashboard(app, exit_code);
  twistmocap::cli::register_discovery_server(app, exit_code);
  twistmocap::cli::register_security(app, exit_code);
  twistmocap::cli::register_soak(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "twistmocap: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const twistmocap::io::InputError& e) {
    std::cerr << "twistmocap: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "twistmocap: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
