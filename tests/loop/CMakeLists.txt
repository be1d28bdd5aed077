# The control loop's tests: its behaviour on a small exact plant (fast, label `loop`), and closed
# loops on the MuJoCo plant with the files of models/ (label `closed-loop`: tracking bounds per
# body, the other controllers, guarding volunteers; each case simulates 20–42 s, about 1 s of
# wall time). `ctest -L loop` runs both (-L takes a regular expression); `ctest -LE closed-loop`
# leaves out the simulations.
dorsa_add_test(loop_behaviour_test
  SOURCES loop_behaviour_test.cpp
  LIBS dorsa_engine_loop dorsa_dsl
  PROPERTIES LABELS loop TIMEOUT 60)
dorsa_add_test(loop_closed_loop_test
  SOURCES closed_loop_test.cpp
  LIBS dorsa_engine_loop dorsa_dsl
  PROPERTIES LABELS closed-loop TIMEOUT 120)
dorsa_add_test(loop_control_period_test
  SOURCES control_period_test.cpp
  LIBS dorsa_engine_loop dorsa_dsl
  PROPERTIES LABELS loop TIMEOUT 60)
dorsa_add_test(loop_stop_restart_test
  SOURCES stop_restart_test.cpp
  LIBS dorsa_engine_loop dorsa_dsl rapidcheck rapidcheck_gtest
  PROPERTIES LABELS loop TIMEOUT 120)
dorsa_add_test(loop_force_yield_test
  SOURCES force_yield_test.cpp
  LIBS dorsa_engine_loop dorsa_dsl
  PROPERTIES LABELS closed-loop TIMEOUT 180)
dorsa_add_test(loop_start_ramp_test
  SOURCES start_ramp_test.cpp
  LIBS dorsa_engine_loop dorsa_dsl
  PROPERTIES LABELS closed-loop TIMEOUT 120)
