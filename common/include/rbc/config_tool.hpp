#pragma once
// The command line of a tool that takes one TOML config and --set overrides (shapegen,
// stretch): parsing, --version, the help footer with the exit codes and every config key, and
// the mapping of errors to exit codes (2 bad input, 4 an output could not be written).
#include <functional>
#include <string>

#include "rbc/config.hpp"

namespace CLI {
class App;
class ParseError;
}  // namespace CLI

namespace rbc {

// What a tool returns for a command-line parse outcome: 0 for --help and --version (printed),
// 2 for a parse error (printed with the usage hint): the documented exit code of bad input,
// not CLI11's own 105-115.
int cli_exit(const CLI::App& app, const CLI::ParseError& e);

struct ConfigTool {
  std::string name;         // "shapegen": the prefix of its error messages
  std::string about;        // the first help line
  std::string set_example;  // shown in the --set help: "membrane.bending=published"
  const config::Schema* schema;
};

// Parses argv, loads the config and calls run. An io::WriteError ends the process with
// std::_Exit(4) (HDF5's exit handler would flush a file whose writes failed again: SIGSEGV);
// any other std::exception returns 2 after "NAME: error: ..." on stderr.
int run_config_tool(int argc, char** argv, const ConfigTool& tool,
                    const std::function<int(const config::Config&)>& run);

}  // namespace rbc
