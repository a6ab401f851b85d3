// The `mice` command line: one executable, subcommands per module.
// Exit status: 0 success, 1 a check or a numerical procedure failed, 2 bad input or usage.
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "apps/commands.hpp"
#include "deep/train/world_comm.hpp"
#include "lib/error.hpp"
#include "lib/version.hpp"

namespace mice::app {

namespace {

// Large solves on virtual machines spent most of their time in 4 KiB page faults
// (docs/benchmarks.md). Started with GLIBC_TUNABLES=glibc.malloc.hugetlb=1 (glibc >=
// 2.35; older ones ignore it), malloc backs large blocks with transparent huge pages.
// Set it and re-execute once, unless the user set GLIBC_TUNABLES or MICE_NO_HUGEPAGES.
void use_huge_pages(char** argv) {
  if (std::getenv("GLIBC_TUNABLES") || std::getenv("MICE_NO_HUGEPAGES")) return;
  if (setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) != 0) return;
  execv("/proc/self/exe", argv);  // returns only on failure: carry on as we are
}

}  // namespace

}  // namespace mice::app

int main(int argc, char** argv) {
  mice::app::use_huge_pages(argv);
  CLI::App root{"mice: memory-driven intrinsic cost estimation for constrained RL"};
  root.require_subcommand(1);
  root.set_version_flag("--version", std::string("mice 0.1.0 (") + mice::git_revision() + ")");
  mice::app::Action action;
  for (const auto add : mice::app::kCommandGroups) add(root, action);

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
    // One line with the prefix of every other error (CLI11's own exit() prints two).
    std::cerr << "mice: error: " << e.what() << " (see --help)\n";
    return mice::kExitBadInput;
  }

  // Run: bad input exits 2, a failed numerical procedure 1.
  try {
    return action ? action() : mice::kExitBadInput;
  } catch (const mice::InputError& e) {
    // Under mpirun every rank meets the same bad input: rank 0 says it.
    if (!mice::deep::secondary_rank_from_environment())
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
