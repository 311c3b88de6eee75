// twistmocap recover: a session file cut short (a killed recorder, a full disk) rewritten whole,
// with its summary and index (io::recover_mcap), so every tool opens it.

#include <memory>
#include <string>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "twistmocap/io/mcap_reader.hpp"
#include "twistmocap/io/mcap_writer.hpp"

namespace twistmocap::cli {
namespace {

struct RecoverOptions {
  std::string in, out;
  bool quiet = false;
};

int run_recover(const RecoverOptions& o) {
  if (o.in == o.out) throw std::invalid_argument("recover: give a different output file (the input is read as it is)");
  bool truncated = false;
  std::string reason;
  {
    const io::McapReader reader(o.in);  // InputError (exit 2) when it is not MCAP at all
    truncated = reader.truncated();
    reason = reader.truncation_reason();
  }
  std::uint64_t kept = 0;
  try {
    kept = io::recover_mcap(o.in, o.out);
  } catch (const io::McapWriteError& e) {
    fmt::print(stderr, "twistmocap recover: cannot write {}\n", e.what());
    return 1;
  }
  if (!o.quiet)
    fmt::print("twistmocap recover: {} -> {}: {} messages kept{}\n", o.in, o.out, kept,
               truncated ? " (the input was cut short: " + reason + ")" : " (the input was complete)");
  return 0;
}

}  // namespace

void register_recover(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "recover",
      "Rewrite a session file that was cut short (recorder killed, disk full) as a complete MCAP file with\n"
      "summary and index: everything up to the last flushed chunk is kept (docs/recording.md).");
  auto o = std::make_shared<RecoverOptions>();
  sub->add_option("in", o->in, "The damaged session file")->required()->check(CLI::ExistingFile);
  sub->add_option("out", o->out, "The complete file to write")->required();
  sub->add_flag("--quiet", o->quiet, "No summary line");
  sub->callback([o, &exit_code] { exit_code = guarded("recover", [&] { return run_recover(*o); }); });
}

}  // namespace twistmocap::cli
