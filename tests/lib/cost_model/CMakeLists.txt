# lib/cost_model: the MICE cost model (memory, eq. 3-5, the released variant, G_phi, keys).
mice_add_test_suite(test_cost unit SOURCES test_cost_model.cpp LIBS mice_cost)
