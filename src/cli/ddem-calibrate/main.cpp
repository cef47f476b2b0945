// ddem-calibrate TARGET.json -o DIR [--tables DIR] [--no-verify] [--jobs N] [-q]: the same
// command as `ddem calibrate` (cli/calibrate.cpp) as an executable of its own.
// Exit codes: 0 ok, 1 internal error, 2 invalid input, 3 numerical failure, 4 no model reaches
// the target.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.hpp"
#include "core/error.hpp"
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
  try {
    return ddem::cli::calibrate(args, "ddem-calibrate");
  } catch (const ddem::InputError& e) {
    for (const auto& line : e.problems()) std::cerr << line << "\n";
    return ddem::cli::kExitInput;
  } catch (const ddem::NumericalError& e) {
    std::cerr << "numerical failure: " << e.what() << "\n";
    return ddem::cli::kExitNumerical;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return ddem::cli::kExitInternal;
  }
}
