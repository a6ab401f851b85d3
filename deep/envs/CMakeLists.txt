# mice_deep_envs: the Safety-Gymnasium velocity and navigation tasks on MuJoCo 2.2.2 (Debian
# libmujoco-dev), with the project's own model files in assets/, and a vector of
# environments of either family on threads.
find_package(mujoco REQUIRED)
find_package(Threads REQUIRED)
# Debian's mujoco 2.2.2 target lists /usr/include/libqhull_r/, which need not exist
# (libqhull-dev is not a dependency); keep only the include folders that exist.
get_target_property(MICE_MUJOCO_INCLUDES mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(MICE_MUJOCO_EXISTING_INCLUDES "")
foreach(dir IN LISTS MICE_MUJOCO_INCLUDES)
  if(EXISTS "${dir}")
    list(APPEND MICE_MUJOCO_EXISTING_INCLUDES "${dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES
                      "${MICE_MUJOCO_EXISTING_INCLUDES}")
add_library(mice_deep_envs
  tasks.cpp
  env.cpp
  velocity_env.cpp
  nav_world.cpp
  nav_env.cpp
  vector_env.cpp
)
target_link_libraries(mice_deep_envs PUBLIC mice_lib mujoco::mujoco Threads::Threads)
# Where the model files are found at run time unless MICE_ASSETS overrides it.
target_compile_definitions(mice_deep_envs PRIVATE MICE_ENVS_ASSET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets")
