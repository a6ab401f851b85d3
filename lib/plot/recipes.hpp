// The figure recipes of plots/*.gp, embedded into the library at build time
// (lib/plot/embed_recipes.cmake), so that the binary draws without the source tree.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace mice::plot {

/// One gnuplot recipe: plots/<name>.gp and its text.
struct Recipe {
  std::string_view name;  ///< file name without ".gp", e.g. "curves"
  std::string_view text;  ///< the whole file
};

/// Every embedded recipe, sorted by name.
const std::vector<Recipe>& recipes();

/// The recipe plots/<name>.gp; throws InputError for an unknown name.
const Recipe& recipe(std::string_view name);

}  // namespace mice::plot
