# deep/: one folder per sub-library.
add_subdirectory(envs)
add_subdirectory(nets)
add_subdirectory(algos)
add_subdirectory(train)
