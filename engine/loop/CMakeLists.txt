add_library(dorsa_engine_loop STATIC
  control_period.cpp
  pacer.cpp
  simulation.cpp
  therapy_loop.cpp
)
target_include_directories(dorsa_engine_loop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_loop
  PUBLIC dorsa_engine_model dorsa_engine_trajectory dorsa_engine_control dorsa_engine_safety
         dorsa_engine_plant dorsa_engine_force
  PRIVATE fmt::fmt dorsa_warnings)
