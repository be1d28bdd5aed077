# dorsa_plan: the plan types every library shares (header-only).
add_library(dorsa_plan INTERFACE)
target_include_directories(dorsa_plan INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_plan INTERFACE Eigen3::Eigen)

# dorsa_text: plain-text helpers every library's readers share, with no dependency of their own:
# the "did you mean" (closest_word.hpp) and reading a file bounded in size (text_file.hpp).
add_library(dorsa_text STATIC text/text_file.cpp)
target_include_directories(dorsa_text PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_text PRIVATE fmt::fmt dorsa_warnings)

# dorsa_settings: the one reader of settings files (TOML): bounded, table-driven, one wording of
# diagnostics (docs/settings.md). dsl and engine both use it; it knows only Diagnostic.
add_library(dorsa_settings STATIC settings/settings_file.cpp)
target_include_directories(dorsa_settings PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_settings
  PUBLIC dorsa_plan dorsa_text tomlplusplus::tomlplusplus
  PRIVATE fmt::fmt dorsa_warnings)

# dorsa_dsl: the therapy language — script text → checked Plan, patient profiles, diagnostics.
add_library(dorsa_dsl STATIC
  parser/grammar.cpp
  parser/parse.cpp
  parser/prescan.cpp
  parser/syntax_messages.cpp
  checker.cpp
  diagnostics.cpp
  expander.cpp
  patient_profile.cpp
  reporter.cpp
  resolver.cpp
  source_text.cpp
  suggest.cpp
  summary.cpp
  wording.cpp
)
target_include_directories(dorsa_dsl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_dsl
  PUBLIC dorsa_plan dorsa_text dorsa_settings
  PRIVATE Boost::headers tomlplusplus::tomlplusplus fmt::fmt dorsa_warnings)
