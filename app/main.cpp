// quadtune: offline gain tuning for quadrotor flight controllers.
#include <algorithm>
#include <exception>
#include <iostream>
#include <string>

#include "app/cli.hpp"
#include "app/command_registry.hpp"
#include "app/exit_codes.hpp"
#include "core/version.hpp"

namespace quadtune::app {
std::vector<CommandSpec>& command_registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}
}  // namespace quadtune::app

int main(int argc, char** argv) {
  using namespace quadtune::app;
  Command root{std::string("quadtune ") + quadtune::version() +
               " - gain tuning for quadrotor flight controllers by closed-loop simulation\n"
               "(Miranda-Colorado & Aguilar 2019, and beyond). See README.md and docs/."};
  root.set_version_flag("--version", std::string("quadtune ") + quadtune::version());
  root.require_subcommand(1);
  int exit_code = 0;
  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandSpec& a, const CommandSpec& b) { return a.order < b.order; });
  for (auto& spec : registry) spec.add(root, exit_code);
  root.footer(kExitCodesHelp);
  // After a command's own footer (its definitions), if it has one.
  for (Command* cmd : root.subcommands())
    cmd->footer(cmd->get_footer().empty() ? std::string(kExitCodesHelp)
                                          : cmd->get_footer() + "\n\n" + kExitCodesHelp);
  try {
    if (const auto ended = root.parse(argc, argv)) return *ended;
  } catch (const std::exception& e) {
    std::cerr << "quadtune: error: " << e.what() << "\n";
    return exit_code_for(e);
  }
  return exit_code;
}
