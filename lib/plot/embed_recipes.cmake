# Writes OUTPUT, a C++ file holding every recipe RECIPE_DIR/*.gp (plots/) as a string
# literal, so that the binary draws without the source tree.
# Run by lib/plot/CMakeLists.txt at build time: `cmake -DOUTPUT=... -DRECIPE_DIR=... -P`.
file(GLOB RECIPES ${RECIPE_DIR}/*.gp)
list(SORT RECIPES)
set(body "// Generated from plots/*.gp by lib/plot/embed_recipes.cmake; do not edit.\n")
string(APPEND body "#include \"lib/plot/recipes.hpp\"\n\nnamespace mice::plot {\n\n")
string(APPEND body "const std::vector<Recipe>& recipes() {\n  static const std::vector<Recipe> all = {\n")
foreach(file IN LISTS RECIPES)
  get_filename_component(name ${file} NAME_WE)
  file(READ ${file} text)
  if(text MATCHES "\\)mice_gp\"")
    message(FATAL_ERROR "${file} holds the raw-string delimiter )mice_gp\"")
  endif()
  string(APPEND body "      {\"${name}\", R\"mice_gp(${text})mice_gp\"},\n")
endforeach()
string(APPEND body "  };\n  return all;\n}\n\n}  // namespace mice::plot\n")
# Rewrite only on a change, so that an unchanged recipe does not rebuild the library.
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
endif()
if(NOT "${old}" STREQUAL "${body}")
  file(WRITE ${OUTPUT} "${body}")
endif()
