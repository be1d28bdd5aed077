# dorsa_engine_control: the super-twisting differentiator, the twisting controller (explicit and
# implicit), eq. 11 per joint, the controller variants' settings (models/controllers/*.toml) and
# the set of 23 controllers the loop steps every T.
add_library(dorsa_engine_control STATIC
  super_twisting_differentiator.cpp
  chain_kalman_filter.cpp
  twisting_controller.cpp
  joint_controller.cpp
  controller_settings.cpp
  controller_set.cpp
)
target_include_directories(dorsa_engine_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_control
  PUBLIC dorsa_engine_model dorsa_plan dorsa_settings
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt dorsa_warnings)
