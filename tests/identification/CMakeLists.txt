# The identification's estimator on synthetic data (label `identification`), and through the
# MuJoCo plant in closed loop on every dummy and volunteer (label `closed-loop`).
dorsa_add_test(identification_estimator_test
  SOURCES estimator_test.cpp
  LIBS dorsa_engine_identification dorsa_engine_trajectory
  PROPERTIES LABELS identification TIMEOUT 60)
dorsa_add_test(identification_closed_loop_test
  SOURCES closed_loop_identification_test.cpp
  LIBS dorsa_engine_identification dorsa_engine_loop dorsa_dsl
  PROPERTIES LABELS closed-loop TIMEOUT 180)
