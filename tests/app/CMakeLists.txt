# The dorsa command end to end: the real binary as a process, with real sessions on disk and real
# signals (SIGINT, SIGTERM, SIGKILL).
dorsa_add_test(app_run_test
  SOURCES run_command_test.cpp
  LIBS nlohmann_json::nlohmann_json
  PROPERTIES LABELS "app;end-to-end" TIMEOUT 300)
target_compile_definitions(app_run_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
add_dependencies(app_run_test dorsa)

# The control thread allocates nothing once started, on `dorsa run --sim`'s real path (the
# session sink is the app's, compiled in): this binary replaces the global operator new.
dorsa_add_test(app_control_thread_allocation_test
  SOURCES control_thread_allocation_test.cpp ${PROJECT_SOURCE_DIR}/app/session_sink.cpp
  LIBS dorsa_sessions dorsa_engine dorsa_dsl fmt::fmt
  PROPERTIES LABELS "app;loop" TIMEOUT 300)

# The patient registry, the clinical report (HTML, PDF) and progress, end to end; headless
# Chromium renders the pages.
dorsa_add_test(app_reports_test
  SOURCES patients_reports_test.cpp
  LIBS dorsa_sessions dorsa_dsl nlohmann_json::nlohmann_json
  PROPERTIES LABELS "app;end-to-end" TIMEOUT 300)
target_compile_definitions(app_reports_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
add_dependencies(app_reports_test dorsa)
dorsa_add_test(app_fault_test
  SOURCES fault_injection_test.cpp
  LIBS nlohmann_json::nlohmann_json
  PROPERTIES LABELS "app;end-to-end" TIMEOUT 300)
target_compile_definitions(app_fault_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
add_dependencies(app_fault_test dorsa)
