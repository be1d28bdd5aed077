dorsa_add_test(sessions_test
  SOURCES recorder_test.cpp telemetry_file_test.cpp reader_test.cpp metrics_test.cpp
          report_test.cpp listing_test.cpp patient_registry_test.cpp clinical_test.cpp
          manifest_test.cpp
  LIBS dorsa_sessions fmt::fmt)

# The process the crash-safety test kills.
add_executable(session_crash_writer session_crash_writer.cpp)
target_link_libraries(session_crash_writer PRIVATE dorsa_sessions dorsa_warnings)
target_include_directories(session_crash_writer PRIVATE ${PROJECT_SOURCE_DIR})

dorsa_add_test(sessions_crash_safety_test
  SOURCES crash_safety_test.cpp
  LIBS dorsa_sessions)
add_dependencies(sessions_crash_safety_test session_crash_writer)
target_compile_definitions(sessions_crash_safety_test PRIVATE
  DORSA_CRASH_WRITER="$<TARGET_FILE:session_crash_writer>")

# End to end through the dorsa binary.
if(TARGET dorsa)
  dorsa_add_test(sessions_cli_test
    SOURCES cli_test.cpp
    LIBS dorsa_sessions)
  add_dependencies(sessions_cli_test dorsa)
  target_compile_definitions(sessions_cli_test PRIVATE DORSA_BINARY="$<TARGET_FILE:dorsa>")

  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    # The report's keys, event kinds and outcomes against their one definition and against what
    # scripts/results.py reads, on a real session.
    dorsa_add_test(sessions_report_keys_test
      SOURCES report_keys_test.cpp
      LIBS dorsa_sessions nlohmann_json::nlohmann_json
      PROPERTIES LABELS end-to-end TIMEOUT 120)
    add_dependencies(sessions_report_keys_test dorsa)
    target_compile_definitions(sessions_report_keys_test PRIVATE
      DORSA_BINARY="$<TARGET_FILE:dorsa>" DORSA_PYTHON="${Python3_EXECUTABLE}")

    # scripts/results.sh end to end on a tiny therapy: the document's numbers are the reports'.
    add_test(NAME results_generator_test
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/results_generator_test.py
                     --dorsa $<TARGET_FILE:dorsa>
                     --generator ${PROJECT_SOURCE_DIR}/scripts/results.sh)
    set_tests_properties(results_generator_test PROPERTIES
      ENVIRONMENT "DORSA_MODELS=${DORSA_SOURCE_MODELS_DIR}" TIMEOUT 180 LABELS end-to-end)
  endif()
endif()
