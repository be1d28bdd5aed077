# One tick of eq. 5's identification against one control tick of the default controller, in the
# same run (docs/force.md, "Identification (eq. 5)").
dorsa_add_bench(identification_bench
  SOURCES identification_bench.cpp
  LIBS dorsa_engine_identification dorsa_engine_control dorsa_engine_trajectory dorsa_engine_plant)
