# mice_deep_train: configuration keys, the training loop, run directories, evaluation,
# sweeps, and the world communicator of data-parallel runs (MPI when libopenmpi-dev is
# installed; the same binary also runs without a launcher).
# The presets (deep/train/presets/*.json) are compiled in, so the binary works anywhere;
# CMake re-runs when one of them changes.
set(MICE_PRESETS omnisafe-cpo omnisafe-cppopid omnisafe-ppolag omnisafe-trpolag omnisafe-cup
                 omnisafe-pposaute omnisafe-trposaute omnisafe-pposimmerpid omnisafe-trposimmerpid
                 mice-authors mice-paper)
set(MICE_PRESET_TEXTS "")
set(MICE_PRESET_NAMES "")
list(LENGTH MICE_PRESETS MICE_PRESET_COUNT)
foreach(name IN LISTS MICE_PRESETS)
  set(file ${CMAKE_CURRENT_SOURCE_DIR}/presets/${name}.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  file(READ ${file} text)
  string(APPEND MICE_PRESET_TEXTS "R\"mice_preset(${text})mice_preset\",\n")
  string(APPEND MICE_PRESET_NAMES "\"deep/train/presets/${name}.json\",")
endforeach()
configure_file(preset_files.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/preset_files.cpp @ONLY)

add_library(mice_deep_train config.cpp trainer.cpp run.cpp evaluate.cpp curves.cpp sweep.cpp
  world_comm.cpp preset.cpp ${CMAKE_CURRENT_BINARY_DIR}/preset_files.cpp)
target_link_libraries(mice_deep_train PUBLIC mice_deep_algos mice_deep_envs mice_stats)
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_link_libraries(mice_deep_train PRIVATE MPI::MPI_C)
  # The C API only: no C++ bindings (Open MPI, MPICH).
  target_compile_definitions(mice_deep_train PRIVATE MICE_HAVE_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
else()
  message(STATUS "MPI not found: mice train runs one process (scripts/install-deps.sh installs it)")
endif()
