#pragma once
// Self-registration of imacatch sub-commands. A cmd_<name>.cpp file defines
//   static const imacatch::app::CommandRegistrar reg{"name", "help", &setup_fn};
// where setup_fn(CLI::App& sub) adds options and a callback to the sub-command. The callback
// reports failure by throwing imacatch::app::CommandError (message printed, exit code kept).
#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace imacatch::app {

struct CommandError : std::runtime_error {
  explicit CommandError(const std::string& what, int exit_code = 1)
      : std::runtime_error(what), code(exit_code) {}
  int code;
};

struct CommandEntry {
  std::string name;
  std::string help;
  std::function<void(CLI::App&)> setup;
};

inline std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> entries;
  return entries;
}

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string help, std::function<void(CLI::App&)> setup) {
    command_registry().push_back({std::move(name), std::move(help), std::move(setup)});
  }
};

}  // namespace imacatch::app
