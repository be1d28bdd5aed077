# One control tick for all 23 joints (issue 3, Speed: < 2 µs): every controller variant of
# models/controllers/, alone and with the references' evaluation.
dorsa_add_bench(control_bench
  SOURCES control_bench.cpp
  LIBS dorsa_engine_control dorsa_engine_trajectory dorsa_engine_plant)
