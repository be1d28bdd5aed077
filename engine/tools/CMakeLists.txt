# dorsa_engine_tools: what engineers run offline, beside the engine but never in its loop —
# reading a recorded signal from CSV and running the super-twisting differentiator over it
# (`dorsa differentiate`), and fitting the kinematic map's first-order arm rows.
add_library(dorsa_engine_tools STATIC
  signal_csv.cpp
  offline_differentiation.cpp
  arm_row_fit.cpp
)
target_include_directories(dorsa_engine_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_tools
  PUBLIC dorsa_engine_control dorsa_engine_plant dorsa_plan
  PRIVATE fmt::fmt dorsa_warnings)

# The tool that fits the kinematic map's first-order arm rows (docs/plant.md, "Kinematic map").
find_package(CLI11 REQUIRED)
add_executable(dorsa_fit_arm_rows fit_arm_rows.cpp)
target_link_libraries(dorsa_fit_arm_rows PRIVATE dorsa_engine_tools CLI11::CLI11 fmt::fmt dorsa_warnings)
target_compile_definitions(dorsa_fit_arm_rows PRIVATE DORSA_SOURCE_MODELS_DIR="${DORSA_SOURCE_MODELS_DIR}")
