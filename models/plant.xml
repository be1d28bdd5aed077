<!--
  The simulated plant: the orthosis (orthosis.xml, included as it is) and the patient's trunk that
  its six pads hold (docs/plant.md). The trunk written here is the design
  body, the 1.70 m, 80 kg adult the orthosis is dimensioned for (paper §2.1); a profile in
  models/bodies/ (engine/plant/body) replaces its masses, joint centre heights,
  stiffness and damping when the plant is made, so the same file serves the foam dummies and both
  volunteers.

  The pelvis is fixed to the world. Each spinal level is a ball joint written as three hinges
  crossing at the joint centre, in the column's order — flexion (+y), side flexion to the left
  (−x), axial rotation to the left (+z) — so that each anatomical axis has its own stiffness (a
  MuJoCo ball joint has one isotropic stiffness) and a posture sets the trunk's hinges to exactly the
  angles it sets the column's joints to. Gimbal lock would need 90° of side flexion.

  Body points: one site per pad where that pad is strapped to the body, its z axis the body's
  inward surface normal there. The pads are attached in the neutral posture, so each body point is
  where its pad sits with every joint at 0; the plant recomputes them from the pads for a body of
  another build. The pads are compliant straps (engine/plant/simulated_orthosis.cpp), not welds.
-->
<mujoco model="dorsa-plant">
  <include file="orthosis.xml"/>

  <default>
    <default class="trunk_hinge">
      <!-- Stiffness, damping and postural control come from the profile at run time. -->
      <joint type="hinge" limited="false" armature="0" damping="0" stiffness="0"/>
    </default>
    <default class="body">
      <geom contype="0" conaffinity="0" group="0" rgba="0.93 0.78 0.66 0.6"/>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" pos="0 0 0">
      <geom class="body" type="ellipsoid" pos="0.02 0 -0.06" size="0.10 0.16 0.08" mass="11"/>
      <site name="body_hip_left" pos="0 0.17 -0.05" zaxis="0 -1 0"/>
      <site name="body_hip_right" pos="0 -0.17 -0.05" zaxis="0 1 0"/>

      <!-- L5–S1 to T12–L1: the lumbar spine and the abdomen around it. -->
      <body name="trunk_lumbar" pos="0 0 0">
        <joint name="lumbar_flexion" class="trunk_hinge" axis="0 1 0"/>
        <joint name="lumbar_side_flexion" class="trunk_hinge" axis="-1 0 0"/>
        <joint name="lumbar_rotation" class="trunk_hinge" axis="0 0 1"/>
        <!-- de Leva 1996, male: 2/3 of the middle trunk (16.33 % of 80 kg); docs/plant.md. -->
        <inertial pos="0.04 0 0.10" mass="8.71" diaginertia="0.078 0.051 0.071"/>
        <geom class="body" type="ellipsoid" pos="0.02 0 0.10" size="0.10 0.15 0.11"/>
        <site name="body_abdomen_left" pos="0.08 0.12 0.18" zaxis="-0.832 -0.555 0"/>
        <site name="body_abdomen_right" pos="0.08 -0.12 0.18" zaxis="-0.832 0.555 0"/>

        <!-- T12–L1 up: thorax, shoulders, head and arms. -->
        <body name="trunk_thoracic" pos="0 0 0.20">
          <joint name="thoracic_flexion" class="trunk_hinge" axis="0 1 0"/>
          <joint name="thoracic_side_flexion" class="trunk_hinge" axis="-1 0 0"/>
          <joint name="thoracic_rotation" class="trunk_hinge" axis="0 0 1"/>
          <!-- de Leva 1996, male: upper trunk, 1/3 middle trunk, head and neck, both upper limbs. -->
          <inertial pos="0.02 0 0.14" mass="30.58" diaginertia="1.20 0.85 0.47"/>
          <geom class="body" type="ellipsoid" pos="0.01 0 0.13" size="0.11 0.17 0.16"/>
          <geom class="body" type="sphere" pos="0.01 0 0.42" size="0.10"/>
          <site name="body_shoulder_left" pos="0.03 0.17 0.25" zaxis="-1 0 0"/>
          <site name="body_shoulder_right" pos="0.03 -0.17 0.25" zaxis="-1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
