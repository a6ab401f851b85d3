# mice_lagrange: Lagrange-multiplier controllers shared by the tabular and deep algorithms.
add_library(mice_lagrange lagrange.cpp pid_lagrange.cpp)
target_link_libraries(mice_lagrange PUBLIC mice_lib mice_nn)
