# mice_train: configuration keys, the training loop, run directories, evaluation.
add_library(mice_train config.cpp trainer.cpp run.cpp evaluate.cpp curves.cpp sweep.cpp)
target_link_libraries(mice_train PUBLIC mice_algos mice_envs)
