# mice_plot: PNG pictures drawn by gnuplot (through gnuplot-iostream) from the recipes of
# plots/*.gp, embedded into the library at build time.
# gnuplot-iostream is a header on Boost.Iostreams (its file_descriptor_sink) and, with
# Boost >= 1.46, Boost.Filesystem (its temporary files; Debian's libboost-*-dev).
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams filesystem)
find_path(GNUPLOT_IOSTREAM_INCLUDE_DIR gnuplot-iostream.h REQUIRED)
file(GLOB MICE_PLOT_RECIPES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plots/*.gp)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/recipes.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/recipes.cpp
          -DRECIPE_DIR=${PROJECT_SOURCE_DIR}/plots -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_recipes.cmake
  DEPENDS ${MICE_PLOT_RECIPES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_recipes.cmake
  COMMENT "embedding plots/*.gp"
  VERBATIM)
add_library(mice_plot plot.cpp ${CMAKE_CURRENT_BINARY_DIR}/recipes.cpp)
target_include_directories(mice_plot SYSTEM PRIVATE ${GNUPLOT_IOSTREAM_INCLUDE_DIR})
target_link_libraries(mice_plot PUBLIC mice_lib PRIVATE Boost::iostreams Boost::filesystem)
