# deep/train: the key table, learning-curve files; `mice train`, `mice sweep`, MPI, faults
# and MICE end to end, and a smoke run of each algorithm on each task.
mice_add_test_suite(test_deep_train unit SOURCES test_config.cpp test_curves.cpp test_normalize.cpp
  LIBS mice_deep_train)

# A smoke run of each algorithm on each velocity task (v1) and each navigation task,
# two tiny epochs each.
foreach(algo cpo pidlag ppo-lag trpo-lag cup ppo-saute trpo-saute ppo-simmerpid trpo-simmerpid
             mice-cpo mice-pidlag mice-ppo-lag mice-trpo-lag
             mice-cup)
  foreach(task Hopper Walker2d HalfCheetah Ant Swimmer Humanoid)
    add_test(NAME test_deep_train:smoke:${algo}:${task}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh $<TARGET_FILE:mice> ${algo}
                     Safety${task}Velocity-v1)
    set_tests_properties(test_deep_train:smoke:${algo}:${task} PROPERTIES LABELS integration)
  endforeach()
  # the navigation tasks (docs/navigation.md), the same two tiny epochs
  foreach(task PointGoal1 CarGoal1 PointCircle1 CarCircle1)
    add_test(NAME test_deep_train:smoke:${algo}:${task}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh $<TARGET_FILE:mice> ${algo}
                     Safety${task}-v0)
    set_tests_properties(test_deep_train:smoke:${algo}:${task} PROPERTIES LABELS integration)
  endforeach()
endforeach()

# Every algorithm bit-identical to the fixtures recorded before the deep update was split
# into parts (skipped, exit 77, on a CPU with other instruction flags).
add_test(NAME test_deep_train:identity
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/identity.sh $<TARGET_FILE:mice>
                 ${CMAKE_CURRENT_SOURCE_DIR}/identity)
set_tests_properties(test_deep_train:identity PROPERTIES LABELS "integration;regression"
                     SKIP_RETURN_CODE 77)

# Determinism, resume bit for bit, evaluation, bad input.
add_test(NAME test_deep_train:cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train_cli.sh $<TARGET_FILE:mice>)
set_tests_properties(test_deep_train:cli PROPERTIES LABELS integration)

# Sweeps: complete, resumable after SIGKILL, split over ranks, bad grids.
add_test(NAME test_deep_train:sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli.sh $<TARGET_FILE:mice>)
set_tests_properties(test_deep_train:sweep PROPERTIES LABELS integration)

# Data-parallel training under mpirun (skipped, exit 77, without mpirun).
add_test(NAME test_deep_train:mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_cli.sh $<TARGET_FILE:mice>)
set_tests_properties(test_deep_train:mpi PROPERTIES LABELS integration SKIP_RETURN_CODE 77)

# Faults of unattended runs: divergence, SIGKILL at random moments, two writers.
add_test(NAME test_deep_train:faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults_cli.sh $<TARGET_FILE:mice>)
set_tests_properties(test_deep_train:faults PROPERTIES LABELS integration)

# MICE-CPO and MICE-PIDLag: h = 0 equals the base algorithm, resume, bad MICE keys.
add_test(NAME test_deep_train:mice COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mice_cli.sh $<TARGET_FILE:mice>)
set_tests_properties(test_deep_train:mice PROPERTIES LABELS integration)

# Presets (train and sweep) and reward / cost normalization end to end.
add_test(NAME test_deep_train:preset COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/preset_cli.sh $<TARGET_FILE:mice>)
set_tests_properties(test_deep_train:preset PROPERTIES LABELS integration)
