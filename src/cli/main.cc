#include <glog/logging.h>

#include <cstdio>

#include "commands.h"
#include "uafusion/util/allocator_tuning.h"

int main(int argc, char** argv) {
  // Freed pyramids and BA problems stay in the heap for the next pair (util/allocator_tuning.h).
  uafusion::KeepFreedMemoryForReuse();
  // Ceres logs recoverable solver events (a damped step that failed) through glog; a user of the
  // CLI gets the result's report instead.
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_logtostderr = true;
  CLI::App app{
      "uafusion: relative camera pose from geometry and learning, each with its uncertainty"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "uafusion 0.1.0");
  int exit_code = 0;
  uafusion::cli::AddPoseCommand(app, &exit_code);
  uafusion::cli::AddGeometricCommand(app, &exit_code);
  uafusion::cli::AddEvalCommand(app, &exit_code);
  uafusion::cli::AddSynthCommand(app, &exit_code);
  uafusion::cli::AddPrepareCommand(app, &exit_code);
  uafusion::cli::AddGencorrCommand(app, &exit_code);
  uafusion::cli::AddFitSigmaCommand(app, &exit_code);
  uafusion::cli::AddAnalyzeCommand(app, &exit_code);
#ifdef UAFUSION_WITH_TORCH
  uafusion::cli::AddTrainCommand(app, &exit_code);
  uafusion::cli::AddAblateCommand(app, &exit_code);
  uafusion::cli::AddCalibrateCommand(app, &exit_code);
  uafusion::cli::AddModelCommand(app, &exit_code);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error.
    std::fprintf(stderr, "uafusion: error: %s (see --help)\n", e.what());
    return e.get_exit_code();
  } catch (const uafusion::cli::CommandError& e) {
    std::fprintf(stderr, "uafusion: error: %s\n", e.what());
    return 1;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "uafusion: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uafusion: internal error: %s\n", e.what());
    return 3;
  }
  return exit_code;
}
