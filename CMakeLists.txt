cmake_minimum_required(VERSION 3.25)
project(mice VERSION 0.1.0 LANGUAGES C CXX)

# Toolchain: C++20, warnings on, Release by default.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(MICE_NATIVE "Optimise for the building machine (-march=native)" ON)
add_compile_options(-Wall -Wextra)
if(MICE_NATIVE)
  # AVX-512 off: GCC 12 reports false -Wmaybe-uninitialized inside its intrinsics.
  add_compile_options(-march=native -mno-avx512f)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# Dependencies: all from Debian packages (scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(mice_umfpack INTERFACE)
target_include_directories(mice_umfpack SYSTEM INTERFACE ${UMFPACK_INCLUDE_DIR})
target_link_libraries(mice_umfpack INTERFACE ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# The git revision, recorded in run outputs.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE MICE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MICE_GIT_REVISION)
  set(MICE_GIT_REVISION "unknown")
endif()

# Modules: lib <- finite_cmdp <- proofs_check; lib <- deep; apps -> all.
add_subdirectory(lib)
add_subdirectory(finite_cmdp)
if(EXISTS ${PROJECT_SOURCE_DIR}/proofs_check/CMakeLists.txt)
  add_subdirectory(proofs_check)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/deep/CMakeLists.txt)
  add_subdirectory(deep)
endif()
add_subdirectory(apps)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
