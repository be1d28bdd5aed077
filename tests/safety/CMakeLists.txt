dorsa_add_test(safety_test
  SOURCES safety_supervisor_test.cpp safety_settings_test.cpp supervisor_rules_test.cpp
          drive_response_test.cpp
          stop_sequence_test.cpp start_ramp_test.cpp
  LIBS dorsa_engine_safety)
