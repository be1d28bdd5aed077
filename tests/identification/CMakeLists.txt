# The identification's estimator on synthetic data (label `identification`), and through the
# MuJoCo plant in closed loop on every dummy and volunteer (label `closed-loop`).
dorsa_add_test(identification_estimator_test
  SOURCES estimator_test.cpp
  LIBS dorsa_engine_identification dorsa_engine_trajectory
  PROPERTIES LABELS identification TIMEOUT 60)
