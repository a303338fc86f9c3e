#pragma once
// Each subcommand lives in its own app/cmd_<name>.cpp and registers itself here with a
// static CommandRegistrar, so adding a command never touches main.cpp. Commands declare their
// flags through app/cli.hpp, so that CLI11's costly header is compiled once (app/cli.cpp).
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli.hpp"

namespace quadtune::app {

/// Bad input from the user (file, key, value): printed as "quadtune: error: ...", exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A command's run function returns the process exit code.
struct CommandSpec {
  int order;  ///< position in --help
  std::function<void(Command& root, int& exit_code)> add;
};

std::vector<CommandSpec>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(int order, std::function<void(Command&, int&)> add) {
    command_registry().push_back({order, std::move(add)});
  }
};

}  // namespace quadtune::app
