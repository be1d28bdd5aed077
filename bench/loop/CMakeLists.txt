# The control loop's costs (docs/performance.md): one control tick, the nominal model, the plant
# at the session's states, and with --sessions whole sessions against raw mj_step in the same run.
dorsa_add_bench(loop_bench
  SOURCES loop_bench.cpp ${PROJECT_SOURCE_DIR}/app/session_sink.cpp
  LIBS dorsa_engine_loop dorsa_engine_identification dorsa_dsl dorsa_sessions)
# Peak memory of recorded sessions of 3, 10 and 30 simulated minutes, each in a child process.
dorsa_add_bench(loop_session_memory
  SOURCES session_memory.cpp ${PROJECT_SOURCE_DIR}/app/session_sink.cpp
  LIBS dorsa_engine_loop dorsa_engine_identification dorsa_dsl dorsa_sessions)
