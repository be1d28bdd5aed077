# The hybrid force part (paper §2.2–2.3, eq. 4): the reference yields to the patient's pad forces
# through an impedance in trunk posture space, and a movement held at the limit is abandoned
# back to neutral. docs/force.md.
add_library(dorsa_engine_force STATIC
  force_settings.cpp
  force_yield.cpp
  impedance_yield.cpp
  return_to_neutral.cpp
  yield_path.cpp
)
target_include_directories(dorsa_engine_force PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_engine_force
  PUBLIC dorsa_plan dorsa_settings dorsa_engine_trajectory Eigen3::Eigen
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus dorsa_warnings)
