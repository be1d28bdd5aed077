# dorsa_engine_plant: the simulated orthosis (MuJoCo model, motors, sensors and the bodies
# it holds), the nominal model the controllers use (eq. 11), and the kinematic map that keeps the
# pads on the body.
find_package(mujoco REQUIRED)

add_library(dorsa_engine_plant STATIC
  mujoco_model.cpp
  orthosis_layout.cpp
  joint_motors.cpp
  sensor_chain.cpp
  body.cpp
  guarding_schedule.cpp
  nominal_orthosis_model.cpp
  simulated_orthosis.cpp
  pad_consistent_kinematic_map.cpp
  fault_injection.cpp
)
target_include_directories(dorsa_engine_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_plant
  PUBLIC dorsa_engine_model dorsa_engine_trajectory dorsa_plan dorsa_settings mujoco::mujoco
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt dorsa_warnings)

