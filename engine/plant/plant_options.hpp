// How a simulated orthosis differs from the nominal model its controllers use, and how it is
// integrated. Robustness to these differences is the point of the paper's controllers.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/plant/fault_injection.hpp"

namespace dorsa::engine {

struct PlantOptions {
  /// Seeds every random draw of the plant: the perturbation, the sensor noise, the guarding.
  std::uint64_t seed = 1;
  /// Each orthosis body's mass and inertia × U[1 − s, 1 + s] (the paper's masses ±20 %).
  double mass_scale_spread = 0.2;
  /// Each joint's friction (frictionloss) and viscous damping × U[1 − s, 1 + s].
  double friction_scale_spread = 0.3;
  /// Each motor's winding resistance and torque constant × U[1 − s, 1 + s] (catalogue
  /// tolerances are about ±10 %; winding temperature moves R by 0.4 %/K).
  double motor_spread = 0.05;
  /// Potentiometer and pressure-sensor noise (quantization is always there).
  bool sensor_noise = true;
  /// Volunteers' guarding episodes; off for tests that need a steady resistance.
  bool guarding = true;
  /// Plant integration step, seconds (docs/plant.md, "Plant step").
  double step_s = 0.001;
  /// How tight the therapist straps each pad: the strap's tension presses the pad on the skin
  /// with this force, balanced by the strap around the body (no net force on either), so that
  /// the pad cell reads it on top of f_ext (docs/plant.md, "Strapping"). The attach check and
  /// the contact-loss rule of the supervisor see it.
  double strap_preload_N = 8.0;
  /// Faults to inject, in any order (fault_injection.hpp).
  std::vector<InjectedFault> faults;

  /// The plant exactly as the nominal model: no perturbation (noise and guarding as given).
  [[nodiscard]] static PlantOptions unperturbed(std::uint64_t seed = 1) {
    PlantOptions options;
    options.seed = seed;
    options.mass_scale_spread = 0.0;
    options.friction_scale_spread = 0.0;
    options.motor_spread = 0.0;
    return options;
  }
};

}  // namespace dorsa::engine
