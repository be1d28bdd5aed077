# dorsa_engine_trajectory: the corrected sigmoid (eq. 24–28), the phase every joint of a segment
# shares, the linear kinematic map of models/, and the immutable reference trajectory.
add_library(dorsa_engine_trajectory STATIC
  segment_phase.cpp
  linear_kinematic_map.cpp
  joint_path_table.cpp
  reference_trajectory.cpp
  reference_csv.cpp
  posture_jacobian.cpp
)
target_include_directories(dorsa_engine_trajectory PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_trajectory
  PUBLIC dorsa_plan dorsa_settings
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt dorsa_warnings)
