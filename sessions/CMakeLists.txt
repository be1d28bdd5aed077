# dorsa_sessions: the session folder (manifest, telemetry, event log), its recorder thread, the
# reader that recovers interrupted sessions, and the metrics and reports computed from telemetry.
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

add_library(dorsa_sessions STATIC
  child_process.cpp
  clinical.cpp
  html_report.cpp
  columns.cpp
  export_csv.cpp
  listing.cpp
  manifest.cpp
  metrics.cpp
  patient_registry.cpp
  posix_file.cpp
  progress.cpp
  recorder.cpp
  report.cpp
  session_paths.cpp
  session_reader.cpp
  telemetry_file.cpp
)
target_include_directories(dorsa_sessions PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_sessions
  PUBLIC dorsa_plan dorsa_text nlohmann_json::nlohmann_json Boost::headers
  PRIVATE fmt::fmt Threads::Threads OpenSSL::Crypto PkgConfig::ZSTD dorsa_warnings)
