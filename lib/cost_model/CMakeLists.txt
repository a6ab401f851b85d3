# mice_cost: the MICE cost model (docs/cost_model.md; paper eq. 3-5), both variants.
add_library(mice_cost
  generator.cpp
  intrinsic.cpp
  memory.cpp
  params.cpp
  release.cpp
)
target_link_libraries(mice_cost PUBLIC mice_lib mice_nn)
