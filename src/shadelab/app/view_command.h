// The `view` subcommand of `shadelab`: the interactive viewer (viewer/viewer.h). Only built
// with the viewer (SHADELAB_HAVE_VIEWER).
#pragma once

namespace CLI {
class App;
}

namespace shadelab::app {

// Adds `shadelab view [FILE] [--width W --height H --split N --backend gl|cpu ...]`. Its
// callback runs the viewer until the window closes and throws shadelab::Error (NoOpenGL
// without a display) for the caller to report.
void addViewCommand(CLI::App& app);

}  // namespace shadelab::app
