// The `mice` command line: one executable, subcommands per module.
// Exit status: 0 success, 1 a check or a numerical procedure failed, 2 bad input or usage.
#include <iostream>

#include "apps/commands.hpp"
#include "lib/error.hpp"

int main(int argc, char** argv) {
  CLI::App root{"mice: memory-driven intrinsic cost estimation for constrained RL"};
  root.require_subcommand(1);
  root.set_version_flag("--version", std::string("mice 0.1.0 (") + MICE_GIT_REVISION + ")");
  mice::app::Action action;
  mice::app::add_demo_command(root, action);
  mice::app::add_cmdp_commands(root, action);
  mice::app::add_bench_commands(root, action);

  // Parse: help and version exit 0, any other usage error exits 2.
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
    return mice::kExitBadInput;
  }

  // Run: bad input exits 2, a failed numerical procedure 1.
  try {
    return action ? action() : mice::kExitBadInput;
  } catch (const mice::InputError& e) {
    std::cerr << "mice: error: " << e.what() << "\n";
    return mice::kExitBadInput;
  } catch (const mice::NumericalError& e) {
    std::cerr << "mice: numerical failure: " << e.what() << "\n";
    return mice::kExitCheckFailed;
  } catch (const std::exception& e) {
    std::cerr << "mice: internal error: " << e.what() << "\n";
    return mice::kExitCheckFailed;
  }
}
