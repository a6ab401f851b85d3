# mice_deep_nets: the Gaussian policy, value critics, the running normalizer and the
# block-wise whole-batch passes.
add_library(mice_deep_nets chunked_batch.cpp critic.cpp gaussian_policy.cpp normalizer.cpp)
target_link_libraries(mice_deep_nets PUBLIC mice_nn)
# GCC 12 reports false -Wuninitialized inside its AVX-512 intrinsics (_mm512_undefined_pd)
# where Eigen vectorizes exp in this file.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND MICE_NATIVE)
  set_source_files_properties(gaussian_policy.cpp PROPERTIES COMPILE_OPTIONS -Wno-uninitialized)
endif()
