// Subcommand registration for the `mice` executable. Each module's commands live
// in their own apps/cmd_*.cpp file and register themselves with MICE_COMMAND, so
// adding a command never edits main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace mice::app {

/// The action a parsed subcommand runs; returns the process exit status.
using Action = std::function<int()>;

/// Adds a group of subcommands to the root app; a parsed one stores its Action.
using Registrar = void (*)(CLI::App& root, Action& action);

/// Registers `add` to be called at start-up; `order` sorts the groups in --help.
/// Groups that add to an existing subcommand use a larger order and look it up:
/// `root.get_subcommand("cmdp")` (order 20) or `root.get_subcommand("bench")` (90).
int register_commands(int order, Registrar add);

/// All registered groups, sorted by order.
std::vector<Registrar> registered_commands();

}  // namespace mice::app

/// Registers a Registrar function at static-initialization time.
#define MICE_COMMAND(order, function) \
  static const int mice_command_##function = ::mice::app::register_commands(order, function)
