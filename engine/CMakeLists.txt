# dorsa_engine: references, controllers, safety, the simulated plant and the control loop.
# Each part is its own static library so that the hot path's dependencies stay visible;
# dorsa_engine gathers them.
add_library(dorsa_engine INTERFACE)
foreach(part model trajectory control plant safety identification force loop)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
    target_link_libraries(dorsa_engine INTERFACE dorsa_engine_${part})
  endif()
endforeach()
# Offline tools, not part of the loop: what `dorsa differentiate` and dorsa_fit_arm_rows use.
add_subdirectory(tools)
