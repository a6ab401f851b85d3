mice_add_test_suite(test_lib unit SOURCES test_json_io.cpp test_table.cpp LIBS mice_lib)
