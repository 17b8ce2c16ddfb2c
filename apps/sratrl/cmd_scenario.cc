// `sratrl scenario list|show|check`: the registered scenarios and their configs as text.
#include <fmt/format.h>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/env/registry.h"

namespace sratrl::cli {

Command AddScenario(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("scenario", "list scenarios, print or check a config");
  cmd->require_subcommand(1);
  CLI::App* list = cmd->add_subcommand("list", "registered scenarios");
  CLI::App* show = cmd->add_subcommand("show", "print a scenario's full config as TOML");
  auto env = std::make_shared<EnvOptions>();
  env->Register(show, "lanechange");
  CLI::App* check = cmd->add_subcommand("check", "parse and validate a TOML config file, print it resolved");
  auto file = std::make_shared<std::string>();
  check->add_option("file", *file, "config file")->required();
  return {cmd, [=] {
            if (list->parsed()) {
              for (const auto& s : env::Scenarios()) fmt::print("{:<16} {}\n", s.name, s.description);
            } else if (show->parsed()) {
              fmt::print("{}", env::ToToml(env->Resolve()));
            } else if (check->parsed()) {
              fmt::print("{}", env::ToToml(env::ParseEnvConfig(ReadFile(*file), *file)));
            }
            return 0;
          }};
}

}  // namespace sratrl::cli
