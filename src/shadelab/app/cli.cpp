#include <shadelab/app/cli.h>

#include <shadelab/app/commands.h>
#include <shadelab/app/flags.h>
#include <shadelab/core/error.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

namespace shadelab::app {

int runCli(int argc, char** argv) {
  CLI::App app{
      "shadelab: a laboratory for shading algorithms in 3D (flat, Gouraud and Phong shading "
      "x Lambert, Phong, Blinn-Phong, Cook-Torrance, ... on OpenGL and on a CPU reference rasterizer)",
      "shadelab"};
  app.set_version_flag("--version", std::string("shadelab ") + SHADELAB_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 ok, 1 internal error, 2 usage, 3 bad input, 4 no OpenGL available.\n"
      "Run `shadelab COMMAND --help` for a command's options.");
  registerCommands(app);
  try {
    checkCommand(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // In the voice of every other error, with the command's help to turn to.
    const std::vector<CLI::App*> parsed = app.get_subcommands();
    std::fprintf(stderr, "shadelab: %s\nRun `shadelab%s --help` for the options.\n", parseErrorMessage(app, e).c_str(),
                 parsed.empty() ? "" : (" " + parsed.back()->get_name()).c_str());
    return int(ExitCode::Usage);
  } catch (const Error& e) {
    std::fprintf(stderr, "shadelab: %s\n", e.what());
    return int(e.exitCode());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "shadelab: out of memory\n");
    return int(ExitCode::BadInput);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shadelab: internal error: %s\n", e.what());
    return int(ExitCode::Internal);
  }
  return int(ExitCode::Ok);
}

}  // namespace shadelab::app
