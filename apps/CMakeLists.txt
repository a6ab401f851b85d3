# The `mice` command line: main.cpp plus every apps/cmd_*.cpp (each registers its
# own subcommands with MICE_COMMAND).
file(GLOB MICE_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(mice main.cpp ${MICE_COMMAND_SOURCES})
target_link_libraries(mice PRIVATE mice_cmdp CLI11::CLI11)
foreach(lib mice_nn mice_cost mice_tabular mice_deep mice_proofs mice_plot)
  if(TARGET ${lib})
    target_link_libraries(mice PRIVATE ${lib})
  endif()
endforeach()
