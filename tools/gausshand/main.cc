// gausshand: real-time articulated hand tracking from depth. One program, many subcommands.
#include <CLI/CLI.hpp>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"gausshand: real-time model-based articulated hand tracking on a CPU"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gausshand 0.1.0");
  int exit_code = 0;
  // Subcommands, in --help order.
  // (each helper adds one line here)
  gausshand::cli::AddGesturesCommand(&app, &exit_code);
  gausshand::cli::AddGestureEvalCommand(&app, &exit_code);
  gausshand::cli::AddDollarEvalCommand(&app, &exit_code);
  gausshand::cli::AddTrainGesturesCommand(&app, &exit_code);
  gausshand::cli::AddInfoCommand(&app, &exit_code);
  gausshand::cli::AddExportGltfCommand(&app, &exit_code);
  gausshand::cli::AddFitModelCommand(&app, &exit_code);
  gausshand::cli::AddEvalCommand(&app, &exit_code);
  gausshand::cli::AddWrapDepthCommand(&app, &exit_code);
  gausshand::cli::AddTrainForestCommand(&app, &exit_code);
  gausshand::cli::AddClassifyCommand(&app, &exit_code);
  gausshand::cli::AddEvalGuidanceCommand(&app, &exit_code);
  gausshand::cli::AddSynthCommand(&app, &exit_code);
  gausshand::cli::AddTrackCommand(&app, &exit_code);
  gausshand::cli::AddLiveCommand(&app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exit_code;
}
