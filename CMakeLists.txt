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
  # AVX-512 stays on where the machine has it: on the project's Zen 5 machine it doubles
  # Eigen's double-precision GEMM (docs/benchmarks.md). GCC 12 reports false
  # -Wmaybe-uninitialized inside Eigen's AVX-512 intrinsics, so that warning is off.
  add_compile_options(-march=native)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# Sanitizers: MICE_SANITIZE builds everything with AddressSanitizer and
# UndefinedBehaviorSanitizer (`make test-asan`); MICE_FUZZ (clang only, `make fuzz`)
# builds the parsers and the libFuzzer targets of fuzz/ with both, and nothing else.
option(MICE_SANITIZE "Build with ASan and UBSan" OFF)
option(MICE_FUZZ "Build the libFuzzer targets of fuzz/ (clang) with ASan and UBSan" OFF)
if(MICE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MICE_FUZZ needs clang (CXX=clang++); this is ${CMAKE_CXX_COMPILER_ID}")
endif()
if(MICE_SANITIZE OR MICE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MICE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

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

# Modules: lib <- finite_cmdp <- proofs_check; lib <- deep; apps -> all.
add_subdirectory(lib)
add_subdirectory(finite_cmdp)
add_subdirectory(deep)
add_subdirectory(proofs_check)
include(CTest)
if(MICE_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(apps)
add_subdirectory(fuzz)
# `make plots`: every figure of docs/img redrawn from docs/results/runs (plots/README.md).
add_custom_target(plots
  COMMAND bash ${PROJECT_SOURCE_DIR}/plots/redraw.sh $<TARGET_FILE:mice>
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "redrawing docs/img from docs/results/runs"
  VERBATIM)
add_dependencies(plots mice)
if(BUILD_TESTING)
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
