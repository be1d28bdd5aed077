# The console's screen models: what each screen shows, apart from drawing (unit-tested alone).
add_library(dorsa_console_model STATIC
  console/plot.cpp
  console/live_sink.cpp
  console/live_view.cpp
  console/catalog.cpp
  console/review_view.cpp
  console/text_fit.cpp
)
target_include_directories(dorsa_console_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_console_model PUBLIC dorsa_sessions dorsa_plan dorsa_dsl dorsa_engine
                                                 Boost::headers fmt::fmt
                                          PRIVATE dorsa_warnings)

find_package(PkgConfig REQUIRED)
pkg_check_modules(NCURSESW REQUIRED IMPORTED_TARGET ncursesw)

add_executable(dorsa
  main.cpp
  inputs.cpp
  prepared_run.cpp
  run_session.cpp
  session_sink.cpp
  run_command.cpp
  demo_command.cpp
  master_sim_command.cpp
  export_command.cpp
  report_command.cpp
  sessions_command.cpp
  check_command.cpp
  plan_command.cpp
  differentiate_command.cpp
  console_command.cpp
  console/terminal.cpp
  console/console_app.cpp
  patient_command.cpp
  progress_command.cpp
  report_inputs.cpp
)
target_include_directories(dorsa PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa PRIVATE dorsa_console_model PkgConfig::NCURSESW dorsa_sessions dorsa_plan dorsa_dsl dorsa_engine dorsa_device dorsa_engine_tools CLI11::CLI11 fmt::fmt tomlplusplus::tomlplusplus dorsa_warnings)
target_compile_definitions(dorsa PRIVATE
  DORSA_VERSION="${PROJECT_VERSION}"
  DORSA_BUILTIN_MODELS_DIR="${DORSA_SOURCE_MODELS_DIR}"
  DORSA_BUILTIN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
