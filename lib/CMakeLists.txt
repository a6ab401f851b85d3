# libmice: what every module shares. Nothing MuJoCo- or MPI-specific.
configure_file(version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
add_library(mice_lib
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  json_io.cpp
  progress.cpp
  table.cpp
)
target_include_directories(mice_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mice_lib PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt OpenMP::OpenMP_CXX)

# Sub-libraries of lib, each with its own CMakeLists.txt when present.
foreach(dir nn cost_model plot lagrange)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
