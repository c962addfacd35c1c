// The command line in one voice with the file formats' messages (scene/messages.h): a flag
// whose value is one of a set of names, and the messages for misspelt commands and flags,
// each with a "did you mean".
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace shadelab::app {

// A check for Option::check: the value must be one of `names` ("--shading: expected one of
// 'flat', 'gouraud', 'phong', got 'phnog'; did you mean 'phong'?"); the help shows the set.
CLI::Validator choice(std::vector<std::string> names);

// Throws Error(Usage) when the first argument is not an option and names no command of
// `app` ("unknown command 'rendr'; did you mean 'render'?"), before CLI11 would call it a
// stray argument.
void checkCommand(const CLI::App& app, int argc, char** argv);

// What to print (after "shadelab: ") for a parse error of `app`: CLI11's message, or for a
// missing command the list of commands, for an unknown flag its closest match among the
// command's flags.
std::string parseErrorMessage(const CLI::App& app, const CLI::ParseError& error);

}  // namespace shadelab::app
