dorsa_add_test(trajectory_tests
  SOURCES
    errata_sigmoid_test.cpp
    segment_phase_test.cpp
    linear_kinematic_map_test.cpp
    joint_path_table_test.cpp
    reference_trajectory_test.cpp
    reference_csv_test.cpp
    posture_jacobian_test.cpp
  LIBS dorsa_engine_trajectory rapidcheck rapidcheck_gtest fmt::fmt)

# `dorsa plan` end to end: runs the built binary.
dorsa_add_test(plan_command_tests
  SOURCES plan_command_test.cpp
  LIBS dorsa_engine_trajectory)
add_dependencies(plan_command_tests dorsa)
