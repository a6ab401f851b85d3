# deep: MuJoCo tasks, policies and critics on Eigen, the on-policy algorithms.
# Each part is its own library; mice_deep bundles them.
add_library(mice_deep INTERFACE)
foreach(dir nets envs algos train)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
foreach(lib mice_deep_nets mice_envs mice_algos mice_train)
  if(TARGET ${lib})
    target_link_libraries(mice_deep INTERFACE ${lib})
  endif()
endforeach()
