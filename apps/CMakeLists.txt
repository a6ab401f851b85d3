# The `mice` command line.
add_executable(mice main.cpp cmd_bench.cpp cmd_cmdp.cpp cmd_demo.cpp)
target_link_libraries(mice PRIVATE mice_cmdp CLI11::CLI11)
