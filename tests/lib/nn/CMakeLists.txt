# lib/nn: MLP finite-difference gradients and Jacobian-vector products, Adam,
# serialization, no allocation after set-up.
mice_add_test_suite(test_nn unit SOURCES alloc_count.cpp test_adam.cpp test_mlp.cpp LIBS mice_nn)
