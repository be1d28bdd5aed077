add_library(dorsa_engine_safety STATIC
  safety_supervisor.cpp
  safety_settings.cpp
  start_ramp.cpp
  stop_sequence.cpp
)
target_include_directories(dorsa_engine_safety PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_safety
  PUBLIC dorsa_engine_model dorsa_plan dorsa_settings
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus dorsa_warnings)
