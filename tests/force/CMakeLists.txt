# The force part on synthetic inputs (fast): the eq. 4 impedance, the pads' projection, the
# yield's thresholds and abandon timer, the plan clock's ceiling, the return to neutral, the
# [force] settings. Closed loops on the MuJoCo plant are in tests/loop/force_yield_test.cpp.
dorsa_add_test(force_test
  SOURCES impedance_yield_test.cpp force_yield_test.cpp force_settings_test.cpp
          return_to_neutral_test.cpp yield_path_test.cpp
  LIBS dorsa_engine_force dorsa_engine_trajectory dorsa_engine_loop)
