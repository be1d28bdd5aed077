# The control library's tests: the ERRATA reference values and runs, the implicit twisting's
# inclusion (rapidcheck), the joint controller on a DC-motor plant and the settings files;
# `dorsa differentiate` end to end.
dorsa_add_test(dorsa_control_test
  SOURCES
    super_twisting_differentiator_test.cpp
    twisting_controller_test.cpp
    reference_simulation_test.cpp
    joint_controller_test.cpp
    controller_settings_test.cpp
    controller_set_test.cpp
  LIBS dorsa_engine_control dorsa_engine_trajectory dorsa_engine_plant rapidcheck rapidcheck_gtest)

dorsa_add_test(dorsa_differentiate_command_test
  SOURCES differentiate_command_test.cpp
  LIBS dorsa_plan)
add_dependencies(dorsa_differentiate_command_test dorsa)
target_compile_definitions(dorsa_differentiate_command_test PRIVATE DORSA_EXE="$<TARGET_FILE:dorsa>")
