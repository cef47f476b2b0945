// The one mapping from ddem's errors to its documented exit codes (README "Exit codes"), shared
// by the ddem and ddem-calibrate executables.
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "core/error.hpp"

namespace ddem::cli {

int run_command(const std::function<int()>& command) {
  try {
    return command();
  } catch (const InputError& e) {
    for (const auto& line : e.lines()) std::cerr << line << "\n";
    return kExitInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // The environment (a path that cannot be read, created or written): input, with the OS reason.
    std::cerr << e.what() << "\n";
    return kExitInput;
  } catch (const NumericalError& e) {
    std::cerr << "numerical failure: " << e.what() << "\n";
    return kExitNumerical;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace ddem::cli
