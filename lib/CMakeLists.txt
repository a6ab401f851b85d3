# libmice: what every module shares. Nothing MuJoCo- or MPI-specific.
# The git revision (with -dirty for uncommitted changes), refreshed at every build so
# that run outputs name the code that made them.
add_custom_target(mice_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "git revision"
  VERBATIM)
find_package(Threads REQUIRED)
add_library(mice_lib
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  comm.cpp
  file_writer.cpp
  json_io.cpp
  params.cpp
  parse.cpp
  progress.cpp
  table.cpp
  thread_pool.cpp
)
add_dependencies(mice_lib mice_revision)
target_include_directories(mice_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mice_lib PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt OpenMP::OpenMP_CXX Threads::Threads)

# Sub-libraries of lib, each with its own CMakeLists.txt (a missing one is an error).
foreach(dir nn cost_model plot lagrange stats)
  add_subdirectory(${dir})
endforeach()
