#include <shadelab/app/flags.h>

#include <shadelab/core/error.h>
#include <shadelab/scene/messages.h>

namespace shadelab::app {

namespace {

std::vector<std::string_view> views(const std::vector<std::string>& names) {
  return std::vector<std::string_view>(names.begin(), names.end());
}

std::vector<std::string> commandNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

std::string commaList(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

CLI::Validator choice(std::vector<std::string> names) {
  std::string description;
  for (const std::string& n : names) description += (description.empty() ? "{" : ",") + n;
  description += "}";
  return CLI::Validator([names](std::string& value) { return scene::choiceError(value, views(names)); }, description);
}

void checkCommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return;
  const std::vector<std::string> names = commandNames(app);
  const std::string given = argv[1];
  for (const std::string& n : names)
    if (n == given) return;
  const std::string guess = scene::closestName(given, views(names));
  throw Error("unknown command '" + given + "'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?") +
                  " (commands: " + commaList(names) + ")",
              ErrorKind::Usage);
}

std::string parseErrorMessage(const CLI::App& app, const CLI::ParseError& error) {
  const std::vector<CLI::App*> parsed = app.get_subcommands();
  if (parsed.empty() && dynamic_cast<const CLI::RequiredError*>(&error))
    return "a command is required: " + commaList(commandNames(app));
  if (!parsed.empty() && dynamic_cast<const CLI::ExtrasError*>(&error)) {
    const CLI::App& command = *parsed.back();
    for (const std::string& arg : command.remaining()) {
      if (arg.rfind("-", 0) != 0) continue;
      const std::string flag = arg.substr(0, arg.find('='));
      std::vector<std::string> flags;
      for (const CLI::Option* o : command.get_options())
        for (const std::string& l : o->get_lnames()) flags.push_back("--" + l);
      const std::string guess = scene::closestName(flag, views(flags));
      return "unknown flag '" + flag + "' for `shadelab " + command.get_name() + "`" +
             (guess.empty() ? "" : "; did you mean '" + guess + "'?");
    }
  }
  return error.what();
}

}  // namespace shadelab::app
