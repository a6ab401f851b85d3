# mice_deep_train: configuration keys, the training loop, run directories, evaluation,
# sweeps, and the world communicator of data-parallel runs (MPI when libopenmpi-dev is
# installed; the same binary also runs without a launcher).
add_library(mice_deep_train config.cpp trainer.cpp run.cpp evaluate.cpp curves.cpp sweep.cpp
  world_comm.cpp)
target_link_libraries(mice_deep_train PUBLIC mice_deep_algos mice_deep_envs mice_stats)
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_link_libraries(mice_deep_train PRIVATE MPI::MPI_C)
  # The C API only: no C++ bindings (Open MPI, MPICH).
  target_compile_definitions(mice_deep_train PRIVATE MICE_HAVE_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
else()
  message(STATUS "MPI not found: mice train runs one process (scripts/install-deps.sh installs it)")
endif()
