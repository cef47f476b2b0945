#pragma once
// Where ddem's own data files (data/ of the source tree: the reference sample seed682.json, the
// shipped tables) are found. Never the working folder: a default must mean the same file
// whichever folder ddem is started from.
//
// Search order, first existing folder wins:
//   1. $DDEM_DATA_DIR, if set and non-empty (a user's override; it must exist);
//   2. <prefix>/share/ddem/data, <prefix> = the folder above the running executable's folder
//      (an installed ddem: `cmake --install` puts the files there);
//   3. the source tree's data/ this binary was built from (a build that was not installed).
#include <string>

namespace ddem {

/// The data folder (see above). Throws InputError naming every place tried when none exists.
std::string data_dir();

/// data_dir() + "/" + name.
std::string data_file(const std::string& name);

/// The folder of the shipped micro-macro tables (phi-dem.json, phi-ddem.json), found the same
/// way: $DDEM_TABLES_DIR (must exist), <prefix>/share/ddem/tables, the source tree's
/// results/tables. Throws InputError naming every place tried when none exists.
std::string tables_dir();

}  // namespace ddem
