// ddem-calibrate TARGET.json -o DIR [--tables DIR] [--no-verify] [--jobs N] [-q]: the same
// command as `ddem calibrate` (cli/calibrate.cpp) as an executable of its own.
// Exit codes: those of ddem (cli/commands.hpp, README "Exit codes").
#include <CLI/CLI.hpp>

#include "cli/commands.hpp"
#include "core/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ddem-calibrate: calibrate bonded-disc DEM / DDEM micro parameters to a target"};
  app.set_version_flag("--version", std::string("ddem-calibrate ") + ddem::version() + " (git " +
                                        ddem::git_revision() + ")");
  ddem::cli::CalibrateArgs args;
  ddem::cli::add_calibrate_options(app, args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : ddem::cli::kExitInput;
  }
  return ddem::cli::run_command([&] { return ddem::cli::calibrate(args, "ddem-calibrate"); });
}
