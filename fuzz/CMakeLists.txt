# fuzz: libFuzzer targets for the parsers users feed their own files to (docs/reliability.md
# "Fuzzing"). Each target is one source file defining LLVMFuzzerTestOneInput:
#   cmdp_io       model and policy files (finite_cmdp/io.hpp)
#   train_config  config files, run config.json, sweep grids, key=value (deep/train)
#   checkpoint    checkpoints as --resume and mice eval restore them (deep/train/trainer.hpp)
#   prove_replay  `mice prove --replay` descriptors (proofs_check/suite.hpp replay)
# With -DMICE_FUZZ=ON (clang; `make fuzz`) each becomes a libFuzzer binary fuzz_TARGET
# under ASan and UBSan. In every other build each becomes fuzz_replay_TARGET, which ctest
# runs on the target's corpus (fuzz/corpus/TARGET: the seeds and every crashing input
# found and fixed).
set(mice_fuzz_libs_cmdp_io mice_cmdp)
set(mice_fuzz_libs_train_config mice_deep_train)
set(mice_fuzz_libs_checkpoint mice_deep_train)
set(mice_fuzz_libs_prove_replay mice_proofs)
# Inputs of each corpus that must be accepted whole (its seeds).
set(mice_fuzz_seeds_cmdp_io 4)
set(mice_fuzz_seeds_train_config 4)
set(mice_fuzz_seeds_checkpoint 3)
set(mice_fuzz_seeds_prove_replay 3)

foreach(target cmdp_io train_config checkpoint prove_replay)
  if(MICE_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    set(exe fuzz_${target})
  else()
    add_executable(fuzz_replay_${target} fuzz_${target}.cpp replay_main.cpp)
    set(exe fuzz_replay_${target})
    if(BUILD_TESTING)
      add_test(NAME fuzz:${target}
        COMMAND fuzz_replay_${target} --min-accepted ${mice_fuzz_seeds_${target}}
                ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
      set_tests_properties(fuzz:${target} PROPERTIES LABELS unit)
    endif()
  endif()
  target_link_libraries(${exe} PRIVATE ${mice_fuzz_libs_${target}})
  if(target STREQUAL "prove_replay")
    target_compile_definitions(${exe}
      PRIVATE MICE_PROOFS_CORPUS_DIR="${PROJECT_SOURCE_DIR}/proofs_check/corpus")
  endif()
endforeach()

# Writes the checkpoint target's seeds (run it after a change of the checkpoint format):
#   build/fuzz/fuzz_make_checkpoint_seeds fuzz/corpus/checkpoint
if(NOT MICE_FUZZ)
  add_executable(fuzz_make_checkpoint_seeds make_checkpoint_seeds.cpp)
  target_link_libraries(fuzz_make_checkpoint_seeds PRIVATE mice_deep_train)
endif()
