// Subcommand registration for the `mice` executable. Each module's commands live
// in their own file and register themselves on the root CLI11 app.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace mice::app {

/// The action a parsed subcommand runs; returns the process exit status.
using Action = std::function<int()>;

/// Adds `mice cmdp ...` (generate, solve, optimum).
void add_cmdp_commands(CLI::App& root, Action& action);
/// Adds `mice bench ...`.
void add_bench_commands(CLI::App& root, Action& action);
/// Adds `mice demo`.
void add_demo_command(CLI::App& root, Action& action);

}  // namespace mice::app
