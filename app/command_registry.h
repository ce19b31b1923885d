#pragma once
// Each app/*_command.cc registers its subcommands here at static-initialization time, so
// commands are added by dropping in a file (no shared main to edit).
//
//   static capsim::app::CommandRegistration reg([](CLI::App& app) {
//     auto* cmd = app.add_subcommand("field", "...");
//     ... options ...
//     cmd->callback([=] { ...; throw capsim::app::UsageError("--at: expected X,Y,Z"); });
//   });
//
// Conventions for every command: results on stdout; errors as one line on stderr, exit code 2
// (UsageError: bad input) or 1 (RunFailure: the run itself failed, e.g. a regression bound);
// nothing on stdout and no partial output files when an error occurs.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/input_error.h"

namespace capsim::app {

// Bad input: a file, argument or field that is wrong, or an output that cannot be written. Exit
// code 2.
using UsageError = capsim::InputError;
// The command ran but did not succeed (a bound failed, a run diverged). Exit code 1.
struct RunFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using CommandRegistrar = std::function<void(CLI::App&)>;

inline std::vector<CommandRegistrar>& CommandRegistrars() {
  static std::vector<CommandRegistrar> registrars;
  return registrars;
}

struct CommandRegistration {
  explicit CommandRegistration(CommandRegistrar registrar) {
    CommandRegistrars().push_back(std::move(registrar));
  }
};

}  // namespace capsim::app
