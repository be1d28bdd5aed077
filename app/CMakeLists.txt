add_executable(dorsa
  main.cpp
  inputs.cpp
  run_session.cpp
  session_sink.cpp
  run_command.cpp
  demo_command.cpp
  export_command.cpp
  report_command.cpp
  sessions_command.cpp
  check_command.cpp
  plan_command.cpp
  differentiate_command.cpp
  patient_command.cpp
  progress_command.cpp
  report_inputs.cpp
)
target_include_directories(dorsa PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa PRIVATE dorsa_sessions dorsa_plan dorsa_dsl dorsa_engine CLI11::CLI11 fmt::fmt tomlplusplus::tomlplusplus dorsa_warnings)
target_compile_definitions(dorsa PRIVATE
  DORSA_VERSION="${PROJECT_VERSION}"
  DORSA_BUILTIN_MODELS_DIR="${DORSA_SOURCE_MODELS_DIR}"
  DORSA_BUILTIN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
