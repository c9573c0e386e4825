#include "rbc/config_tool.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "rbc/io.hpp"
#include "rbc/version.hpp"

namespace rbc {

int cli_exit(const CLI::App& app, const CLI::ParseError& e) {
  const int rc = app.exit(e);  // prints the help, the version or the parse error
  return rc == 0 ? 0 : 2;      // CLI11's own codes (105-115) would not be the documented 2
}

int run_config_tool(int argc, char** argv, const ConfigTool& tool,
                    const std::function<int(const config::Config&)>& run) {
  io::ignore_file_size_signal();
  CLI::App app{tool.about + "\n" + version_string()};
  std::string config_path;
  std::vector<std::string> overrides;
  app.add_option("config", config_path, "TOML config file (optional: defaults otherwise)");
  app.add_option("--set,-s", overrides, "Override a config key: --set " + tool.set_example);
  app.set_version_flag("--version", version_string());
  app.footer("Exit codes: 0 done, 2 bad input, 4 an output could not be written (full disk, quota, "
             "permissions; the files under their final names stay complete).\n\nConfig keys (TOML tables = the part "
             "before the dot):\n" + tool.schema->help_text());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  try {
    const auto cfg = config::Config::load(*tool.schema, config_path, overrides);
    return run(cfg);
  } catch (const io::WriteError& e) {
    // the files under their final names are complete (the previous ones where the write
    // failed); HDF5's exit handler is skipped: it would try again to flush a file whose
    // writes failed (SIGSEGV in H5F__close_cb)
    std::fprintf(stderr, "%s: error: cannot write output: %s\n", tool.name.c_str(), e.what());
    std::fflush(nullptr);
    std::_Exit(4);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", tool.name.c_str(), e.what());
    return 2;
  }
}

}  // namespace rbc
