// Subcommands of the gausshand program. Each Add*Command registers one subcommand on `app`;
// its callback stores the exit code in `*exit_code`.
#pragma once

#include <CLI/CLI.hpp>

namespace gausshand::cli {

// (one line per subcommand; keep in the order they appear in --help)
void AddGesturesCommand(CLI::App* app, int* exit_code);
void AddGestureEvalCommand(CLI::App* app, int* exit_code);
void AddDollarEvalCommand(CLI::App* app, int* exit_code);
void AddTrainGesturesCommand(CLI::App* app, int* exit_code);
void AddInfoCommand(CLI::App* app, int* exit_code);
void AddExportGltfCommand(CLI::App* app, int* exit_code);
void AddFitModelCommand(CLI::App* app, int* exit_code);
void AddEvalCommand(CLI::App* app, int* exit_code);
void AddWrapDepthCommand(CLI::App* app, int* exit_code);
void AddTrainForestCommand(CLI::App* app, int* exit_code);
void AddClassifyCommand(CLI::App* app, int* exit_code);
void AddEvalGuidanceCommand(CLI::App* app, int* exit_code);
void AddSynthCommand(CLI::App* app, int* exit_code);
void AddTrackCommand(CLI::App* app, int* exit_code);
void AddLiveCommand(CLI::App* app, int* exit_code);


}  // namespace gausshand::cli
