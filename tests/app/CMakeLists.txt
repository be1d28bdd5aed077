# The dorsa command end to end: the real binary as a process, with real sessions on disk and real
# signals (SIGINT, SIGTERM, SIGKILL).
dorsa_add_test(app_run_test
  SOURCES run_command_test.cpp
  LIBS nlohmann_json::nlohmann_json
  PROPERTIES LABELS "app;end-to-end" TIMEOUT 300)
target_compile_definitions(app_run_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
add_dependencies(app_run_test dorsa)
dorsa_add_test(app_fault_test
  SOURCES fault_injection_test.cpp
  LIBS nlohmann_json::nlohmann_json
  PROPERTIES LABELS "app;end-to-end" TIMEOUT 300)
target_compile_definitions(app_fault_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
add_dependencies(app_fault_test dorsa)
