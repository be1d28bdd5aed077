// engine/trajectory: the joint references of a plan (docs/references.md) and the linear kinematic
// map of models/ (docs/kinematics.md).
//
//   const auto map = load_linear_kinematic_map(models / kKinematicMapFileName);
//   const auto reference = ReferenceTrajectory::build(plan, *map.value);
//   ReferenceCursor cursor;  // one per reader
//   ReferenceSample sample;
//   reference.value->at(t_s, cursor, sample);  // every tick: θ*, θ̇*, θ̈* of the 23 joints
#pragma once

#include "engine/trajectory/joint_path_table.hpp"
#include "engine/trajectory/linear_kinematic_map.hpp"
#include "engine/trajectory/reference_csv.hpp"
#include "engine/trajectory/reference_trajectory.hpp"
#include "engine/trajectory/segment_phase.hpp"
