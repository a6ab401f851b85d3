# mice_nn: multilayer perceptrons on Eigen with flat parameter vectors, Adam,
# gradient clipping. Shared by the deep algorithms and the intrinsic generator.
add_library(mice_nn
  adam.cpp
  gemm.cpp
  json_vec.cpp
  mlp.cpp
)
target_link_libraries(mice_nn PUBLIC mice_lib)
