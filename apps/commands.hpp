// The subcommand groups of the `mice` executable, one file each (apps/cmd_<group>.cpp).
// main.cpp adds them in the order of kCommandGroups, which is the order of `mice --help`.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace mice::app {

/// The action a parsed subcommand runs; returns the process exit status.
using Action = std::function<int()>;

/// Adds a group of subcommands to the root app; a parsed one stores its Action.
using Registrar = void (*)(CLI::App& root, Action& action);

void add_demo_command(CLI::App& root, Action& action);    ///< cmd_demo.cpp: mice demo
void add_cmdp_commands(CLI::App& root, Action& action);   ///< cmd_cmdp.cpp: mice cmdp ...
void add_prove_command(CLI::App& root, Action& action);   ///< cmd_prove.cpp: mice prove
void add_bound_command(CLI::App& root, Action& action);   ///< cmd_bound.cpp: mice bound
void add_train_commands(CLI::App& root, Action& action);  ///< cmd_train.cpp: train, eval
void add_plot_command(CLI::App& root, Action& action);    ///< cmd_plot.cpp: mice plot
void add_sweep_command(CLI::App& root, Action& action);   ///< cmd_sweep.cpp: mice sweep
void add_bench_commands(CLI::App& root, Action& action);  ///< cmd_bench.cpp: mice bench ...
void add_env_commands(CLI::App& root, Action& action);    ///< cmd_env.cpp: mice env ...

/// Every group, in --help order: the one list of the executable's subcommands.
inline constexpr Registrar kCommandGroups[] = {
    add_demo_command, add_cmdp_commands, add_prove_command,  add_bound_command, add_train_commands,
    add_plot_command, add_sweep_command, add_bench_commands, add_env_commands,
};

}  // namespace mice::app
