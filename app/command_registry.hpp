#pragma once
// Each subcommand lives in its own app/cmd_<name>.cpp and registers itself here with a
// static CommandRegistrar, so adding a command never touches main.cpp.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace quadtune::app {

/// Bad input from the user (file, key, value): printed as "quadtune: error: ...", exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A command's run function returns the process exit code.
struct CommandSpec {
  int order;  ///< position in --help
  std::function<void(CLI::App& root, int& exit_code)> add;
};

std::vector<CommandSpec>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(int order, std::function<void(CLI::App&, int&)> add) {
    command_registry().push_back({order, std::move(add)});
  }
};

}  // namespace quadtune::app
