// flowsolver: SPH flow in capillaries and the shear channel. See README.md.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "rbc/config_tool.hpp"
#include "rbc/io.hpp"
#include "rbc/version.hpp"
#include "runner.hpp"

using namespace rbc;

int main(int argc, char** argv) {
  io::ignore_file_size_signal();
  CLI::App app{"flowsolver: weakly compressible SPH flow through capillaries and the shear channel.\n" +
               version_string()};
  std::string scene_path, resume_path, continue_path;
  std::vector<std::string> overrides;
  app.add_option("scene", scene_path, "TOML scene file");
  app.add_option("--set,-s", overrides, "Override a scene key: --set sph.dp=0.5");
  app.add_option("--resume", resume_path, "Continue from a checkpoint (only run.* keys may be overridden)");
  app.add_option("--continue", continue_path,
                 "With a scene: continue from this checkpoint if it exists and was made from the same scene "
                 "(run.* keys aside, which take the scene's values) and the same membrane file content; "
                 "else start afresh, saying why");
  app.set_version_flag("--version", version_string());
  app.footer("Exit codes: 0 finished, 2 bad input, 3 unstable run (outputs so far are valid), "
             "4 an output could not be written (full disk, quota, permissions; the files under their final "
             "names stay complete), 130 interrupted (checkpoint written; continue with --resume).\n\nScene keys:\n" +
             flow::schema().help_text());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
  }
  try {
    if (!resume_path.empty() && !scene_path.empty())
      throw config::ConfigError("give either a scene file or --resume, not both");
    if (!continue_path.empty() && (scene_path.empty() || !resume_path.empty()))
      throw config::ConfigError("--continue needs a scene file and no --resume");
    std::unique_ptr<flow::Runner> runner;
    if (!continue_path.empty()) {
      auto cfg = config::Config::load(flow::schema(), scene_path, overrides);
      flow::resolve_paths(cfg);
      const std::string why = std::filesystem::exists(continue_path)
                                  ? flow::Runner::continue_mismatch(continue_path, cfg)
                                  : "there is no checkpoint " + continue_path;
      if (why.empty()) {
        runner = flow::Runner::resume(continue_path, cfg.overrides_for("run."), std::cout);
      } else {
        std::cout << "starting afresh: " << why << "\n";
        runner = std::make_unique<flow::Runner>(cfg, std::cout);
      }
    } else if (!resume_path.empty()) {
      runner = flow::Runner::resume(resume_path, overrides, std::cout);
    } else {
      auto cfg = config::Config::load(flow::schema(), scene_path, overrides);
      flow::resolve_paths(cfg);
      runner = std::make_unique<flow::Runner>(cfg, std::cout);
    }
    const auto status = runner->run();
    if (status == flow::RunStatus::unstable) {
      std::fprintf(stderr, "flowsolver: %s\n", runner->message().c_str());
      return 3;
    }
    if (status == flow::RunStatus::interrupted) {
      std::fprintf(stderr, "flowsolver: %s\n", runner->message().c_str());
      return 130;
    }
    return 0;
  } catch (const io::WriteError& e) {
    // an output could not be written: the files under their final names are complete (the
    // previous ones where the write failed); HDF5's exit handler is skipped, since it would
    // try again to flush a file whose writes failed (SIGSEGV in H5F__close_cb)
    std::fprintf(stderr, "flowsolver: error: cannot write output: %s\n", e.what());
    std::fflush(nullptr);
    std::_Exit(4);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flowsolver: error: %s\n", e.what());
    return 2;
  }
}
