// Each subcommand adds itself to the app; its callback stores the exit code in *exit_code.
// Data-dependent failures throw CommandError: main prints its one line and exits non-zero.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>

namespace uafusion::cli {

struct CommandError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void AddGeometricCommand(CLI::App& app, int* exit_code);
void AddEvalCommand(CLI::App& app, int* exit_code);
void AddSynthCommand(CLI::App& app, int* exit_code);
void AddPrepareCommand(CLI::App& app, int* exit_code);
void AddGencorrCommand(CLI::App& app, int* exit_code);
void AddFitSigmaCommand(CLI::App& app, int* exit_code);
void AddPoseCommand(CLI::App& app, int* exit_code);
void AddAnalyzeCommand(CLI::App& app, int* exit_code);
#ifdef UAFUSION_WITH_TORCH
void AddTrainCommand(CLI::App& app, int* exit_code);
void AddAblateCommand(CLI::App& app, int* exit_code);
void AddCalibrateCommand(CLI::App& app, int* exit_code);
void AddModelCommand(CLI::App& app, int* exit_code);
#endif

}  // namespace uafusion::cli
