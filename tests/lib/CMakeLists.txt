mice_add_test_suite(test_lib unit SOURCES test_json_io.cpp test_table.cpp test_pid_lagrange.cpp
  test_parse.cpp test_thread_pool.cpp test_stats.cpp test_rng.cpp test_comm.cpp test_params.cpp
  LIBS mice_lib mice_lagrange mice_stats)
