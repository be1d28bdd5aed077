# dorsa_engine_plant: the simulated orthosis (MuJoCo model, motors, sensors, patients and
# dummies), the nominal model the controllers use (eq. 11), and the kinematic map that keeps the
# pads on the body.
find_package(mujoco REQUIRED)

add_library(dorsa_engine_plant STATIC
  mujoco_model.cpp
  orthosis_layout.cpp
  toml_reader.cpp
  joint_motors.cpp
  sensor_chain.cpp
  trunk_profile.cpp
  guarding_schedule.cpp
  nominal_orthosis_model.cpp
  simulated_orthosis.cpp
  pad_consistent_kinematic_map.cpp
  arm_row_fit.cpp
  fault_injection.cpp
)
target_include_directories(dorsa_engine_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_plant
  PUBLIC dorsa_engine_model dorsa_engine_trajectory dorsa_plan mujoco::mujoco
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt dorsa_warnings)

# The tool that fits the kinematic map's first-order arm rows (docs/plant.md, "Kinematic map").
find_package(CLI11 REQUIRED)
add_executable(dorsa_fit_arm_rows tools/fit_arm_rows.cpp)
target_link_libraries(dorsa_fit_arm_rows PRIVATE dorsa_engine_plant CLI11::CLI11 fmt::fmt dorsa_warnings)
target_compile_definitions(dorsa_fit_arm_rows PRIVATE DORSA_SOURCE_MODELS_DIR="${DORSA_SOURCE_MODELS_DIR}")
