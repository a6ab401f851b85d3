# The `mice` command line: main.cpp and one file per subcommand group (the list of
# groups is kCommandGroups in commands.hpp).
add_executable(mice main.cpp cmd_demo.cpp cmd_cmdp.cpp cmd_prove.cpp cmd_bound.cpp
  cmd_train.cpp cmd_plot.cpp cmd_sweep.cpp cmd_bench.cpp cmd_env.cpp)
target_link_libraries(mice PRIVATE mice_cmdp mice_nn mice_cost mice_cmdp_learning mice_deep
  mice_proofs mice_plot CLI11::CLI11)
