#pragma once
// The program's configuration files: the reader lives in dynamics
// (lookahead/dynamics/config_file.hpp), shared with the libraries' own
// configuration readers (rl/muzero's); the commands name it as before.

#include <lookahead/dynamics/config_file.hpp>

namespace lookahead::cli {

using lookahead::ConfigFile;
using lookahead::ConfigSection;

}  // namespace lookahead::cli
