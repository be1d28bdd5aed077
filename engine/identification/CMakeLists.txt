# dorsa_engine_identification: eq. 5's forgetting-factor least squares of the trunk's impedance
# per axis, fed every tick with the measured joints and τ_r.
add_library(dorsa_engine_identification STATIC
  identification_settings.cpp
  trunk_impedance_estimator.cpp
)
target_include_directories(dorsa_engine_identification PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_identification
  PUBLIC dorsa_engine_trajectory dorsa_plan dorsa_settings
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt dorsa_warnings)
