// quadtune: offline gain tuning for quadrotor flight controllers.
#include <algorithm>
#include <exception>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/exit_codes.hpp"

namespace quadtune::app {
std::vector<CommandSpec>& command_registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}
}  // namespace quadtune::app

int main(int argc, char** argv) {
  using namespace quadtune::app;
  CLI::App root{"quadtune " QUADTUNE_VERSION
                " - gain tuning for quadrotor flight controllers by closed-loop simulation\n"
                "(Miranda-Colorado & Aguilar 2019, and beyond). See README.md and docs/."};
  root.set_version_flag("--version", std::string("quadtune ") + QUADTUNE_VERSION);
  root.require_subcommand(1);
  int exit_code = 0;
  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandSpec& a, const CommandSpec& b) { return a.order < b.order; });
  for (auto& spec : registry) spec.add(root, exit_code);
  root.footer(kExitCodesHelp);
  for (CLI::App* cmd : root.get_subcommands([](CLI::App*) { return true; })) cmd->footer(kExitCodesHelp);
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    root.exit(e);
    return exit_code_for(e);
  } catch (const std::exception& e) {
    std::cerr << "quadtune: error: " << e.what() << "\n";
    return exit_code_for(e);
  }
  return exit_code;
}
