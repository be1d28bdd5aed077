<!--
  The Dorsa back orthosis: a 5-joint spinal column behind the patient and six 3-joint arms
  (paper §2.1, Fig. 1–4; structure, names and conventions in docs/kinematics.md; every number
  is explained in docs/plant.md). This file is the orthosis alone: the controllers' nominal model
  (engine/plant/nominal_orthosis_model.hpp) loads it as it is, and plant.xml adds the patient's trunk.

  World frame: x forward (anterior), y to the patient's left, z up, origin at the centre of the
  L5–S1 joint. Every body frame is parallel to the world frame in the neutral posture, where every
  joint is at 0; body positions are offsets in metres.

  Signs (the kinematic map's, models/kinematic-map.toml): alpha1/alpha3 + = flexion (about +y),
  alpha2/alpha4 + = side flexion to the left (about −x), alpha5 + = rotation to the left (about the
  column's own long axis, +z at neutral); theta_i1 + = yaw counter-clockwise seen from above (about
  the mount's vertical axis), theta_i2/theta_i3 + = pitch up (about −y: every arm reaches forward,
  +x, in the neutral posture).

  Masses: aluminium 6061 tubes (2700 kg/m³) — column 40×40×3 mm, 1.20 kg/m; arms 25×25×2 mm,
  0.50 kg/m — modelled as capsules of the tube's mass; a column drive unit (Ø40 mm 150 W class
  motor 0.48 kg, size-25 strain-wave gear 160:1 with its output bearing 0.55 kg, potentiometer and
  housing 0.27 kg) 1.3 kg; an arm drive unit (Ø25 mm 20 W class motor 0.13 kg, Ø42 mm three-stage
  planetary 200:1 0.46 kg, potentiometer and housing 0.11 kg) 0.70 kg; a pad with its pressure
  sensor and strap 0.10 kg. The drives are sized for the admissible pad forces (motors.toml,
  docs/plant.md "Drive sizing"). A drive unit sits on the body proximal to the joint it turns (its
  mass belongs there); its rotor's inertia reflected through the gear is the joint's armature
  (J_m·N², motors.toml).

  Pads: each pad lies on the skin, held by its strap, and its pressure sensor reads along the
  skin's normal. The pad_normal_* sites carry that normal for the controllers' nominal model, on
  the link each arm is mounted on: the kinematic map bends the trunk with the column, so the skin
  under a pad turns with the arm's mount (engine/plant/orthosis_layout.hpp).

  Joint limits equal the ranges in models/kinematic-map.toml (tests/plant checks); damping and
  frictionloss are the gear train's (docs/plant.md). MuJoCo 2.2: limited="true" is explicit.
-->
<mujoco model="dorsa-orthosis">
  <compiler angle="degree" inertiafromgeom="auto"/>
  <!-- Euler: joint damping integrated implicitly; 1 ms chosen in docs/plant.md ("Plant step"). -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <geom contype="0" conaffinity="0" group="1" rgba="0.72 0.74 0.78 1"/>
    <site group="2" size="0.008" rgba="0.9 0.2 0.2 1"/>
    <default class="column_joint">
      <!-- armature = 1.42e-5 kg·m² · 160² (motors.toml [column]); friction and damping of the
           strain-wave gear and the motor's brushes (docs/plant.md). -->
      <joint type="hinge" limited="true" armature="0.3635" damping="1.0" frictionloss="3.0"/>
    </default>
    <default class="arm_joint">
      <!-- armature = 1.1e-6 kg·m² · 200² (motors.toml [arm]). -->
      <joint type="hinge" limited="true" armature="0.044" damping="0.2" frictionloss="0.6"/>
    </default>
    <default class="column_tube">
      <geom type="capsule" size="0.02"/>
    </default>
    <default class="arm_tube">
      <geom type="capsule" size="0.0125"/>
    </default>
    <default class="column_drive">
      <geom type="cylinder" size="0.03 0.06" mass="1.3" rgba="0.25 0.25 0.28 1"/>
    </default>
    <default class="arm_drive">
      <geom type="cylinder" size="0.021 0.05" mass="0.70" rgba="0.25 0.25 0.28 1"/>
    </default>
    <default class="pad">
      <geom type="box" size="0.035 0.035 0.008" mass="0.10" rgba="0.20 0.45 0.80 1"/>
    </default>
  </default>

  <worldbody>
    <!-- The column's base, clamped to the stand at sacrum height 0.16 m behind L5–S1. -->
    <body name="column_base" pos="-0.16 0 0">
      <geom type="box" pos="-0.03 0 -0.06" size="0.03 0.05 0.04" mass="1.5"/>
      <geom class="column_drive" pos="0 -0.07 0" euler="90 0 0"/>  <!-- alpha1's drive -->
      <!-- Bracket across the back to the hip arms, with their yaw drives. -->
      <geom class="column_tube" fromto="0 -0.17 -0.02 0 0.17 -0.02" mass="0.41"/>
      <geom class="arm_drive" pos="0 0.17 -0.05"/>
      <geom class="arm_drive" pos="0 -0.17 -0.05"/>
      <!-- The skin's normal under the hip pads (the pelvis is fixed, as this base). -->
      <site name="pad_normal_hip_left" pos="0.16 0.17 -0.05" zaxis="0 -1 0"/>
      <site name="pad_normal_hip_right" pos="0.16 -0.17 -0.05" zaxis="0 1 0"/>

      <!-- Arm 5: left hip (pad 4, lateral on the iliac crest). -->
      <body name="arm5_yaw" pos="0 0.17 -0.02">
        <joint name="theta51" class="arm_joint" axis="0 0 1" range="-10 10"/>
        <geom class="arm_drive" pos="0 0.03 0.04" euler="90 0 0"/>
        <body name="arm5_upper" pos="0 0 0.04">
          <joint name="theta52" class="arm_joint" axis="0 -1 0" range="-10 10"/>
          <geom class="arm_tube" fromto="0 0 0 0.08 0 0.08" mass="0.057"/>
          <geom class="arm_drive" pos="0.08 0.03 0.08" euler="90 0 0"/>
          <body name="arm5_fore" pos="0.08 0 0.08">
            <joint name="theta53" class="arm_joint" axis="0 -1 0" range="-10 10"/>
            <geom class="arm_tube" fromto="0 0 0 0.08 0 -0.15" mass="0.085"/>
            <geom class="pad" pos="0.08 0 -0.15" zaxis="0 -1 0"/>
            <site name="pad_hip_left" pos="0.08 0 -0.15" zaxis="0 -1 0"/>
          </body>
        </body>
      </body>

      <!-- Arm 6: right hip (pad 5). -->
      <body name="arm6_yaw" pos="0 -0.17 -0.02">
        <joint name="theta61" class="arm_joint" axis="0 0 1" range="-10 10"/>
        <geom class="arm_drive" pos="0 -0.03 0.04" euler="90 0 0"/>
        <body name="arm6_upper" pos="0 0 0.04">
          <joint name="theta62" class="arm_joint" axis="0 -1 0" range="-10 10"/>
          <geom class="arm_tube" fromto="0 0 0 0.08 0 0.08" mass="0.057"/>
          <geom class="arm_drive" pos="0.08 -0.03 0.08" euler="90 0 0"/>
          <body name="arm6_fore" pos="0.08 0 0.08">
            <joint name="theta63" class="arm_joint" axis="0 -1 0" range="-10 10"/>
            <geom class="arm_tube" fromto="0 0 0 0.08 0 -0.15" mass="0.085"/>
            <geom class="pad" pos="0.08 0 -0.15" zaxis="0 1 0"/>
            <site name="pad_hip_right" pos="0.08 0 -0.15" zaxis="0 1 0"/>
          </body>
        </body>
      </body>

      <!-- Lower universal joint at L5–S1 level: alpha1 (sagittal) then alpha2 (frontal). -->
      <body name="column_lumbar_cross" pos="0 0 0">
        <joint name="alpha1" class="column_joint" axis="0 1 0" range="-30 45"/>
        <geom type="box" size="0.025 0.025 0.02" mass="0.15"/>
        <geom class="column_drive" pos="-0.07 0 0" euler="0 90 0"/>  <!-- alpha2's drive -->

        <body name="column_lumbar_link" pos="0 0 0">
          <joint name="alpha2" class="column_joint" axis="-1 0 0" range="-20 20"/>
          <geom class="column_tube" fromto="0 0 0.03 0 0 0.17" mass="0.17"/>
          <geom class="column_drive" pos="0 -0.07 0.20" euler="90 0 0"/>  <!-- alpha3's drive -->
          <!-- Bracket to the abdomen arms, with their yaw drives. -->
          <geom class="arm_tube" fromto="0 -0.12 0.16 0 0.12 0.16" mass="0.12"/>
          <geom class="arm_drive" pos="0 0.12 0.13"/>
          <geom class="arm_drive" pos="0 -0.12 0.13"/>
          <!-- The skin's normal under the abdomen pads: the lumbar body turns with this link. -->
          <site name="pad_normal_abdomen_left" pos="0.24 0.12 0.18" zaxis="-0.832 -0.555 0"/>
          <site name="pad_normal_abdomen_right" pos="0.24 -0.12 0.18" zaxis="-0.832 0.555 0"/>

          <!-- Arm 3: left upper abdomen (pad 2, front-lateral at T12–L1 level). -->
          <body name="arm3_yaw" pos="0 0.12 0.16">
            <joint name="theta31" class="arm_joint" axis="0 0 1" range="-15 15"/>
            <geom class="arm_drive" pos="0 0.03 0.04" euler="90 0 0"/>
            <body name="arm3_upper" pos="0 0 0.04">
              <joint name="theta32" class="arm_joint" axis="0 -1 0" range="-25 40"/>
              <geom class="arm_tube" fromto="0 0 0 0.10 0 0.10" mass="0.071"/>
              <geom class="arm_drive" pos="0.10 0.03 0.10" euler="90 0 0"/>
              <body name="arm3_fore" pos="0.10 0 0.10">
                <joint name="theta33" class="arm_joint" axis="0 -1 0" range="-20 15"/>
                <geom class="arm_tube" fromto="0 0 0 0.14 0 -0.12" mass="0.092"/>
                <geom class="pad" pos="0.14 0 -0.12" zaxis="-0.832 -0.555 0"/>
                <site name="pad_abdomen_left" pos="0.14 0 -0.12" zaxis="-0.832 -0.555 0"/>
              </body>
            </body>
          </body>

          <!-- Arm 4: right upper abdomen (pad 3). -->
          <body name="arm4_yaw" pos="0 -0.12 0.16">
            <joint name="theta41" class="arm_joint" axis="0 0 1" range="-15 15"/>
            <geom class="arm_drive" pos="0 -0.03 0.04" euler="90 0 0"/>
            <body name="arm4_upper" pos="0 0 0.04">
              <joint name="theta42" class="arm_joint" axis="0 -1 0" range="-25 40"/>
              <geom class="arm_tube" fromto="0 0 0 0.10 0 0.10" mass="0.071"/>
              <geom class="arm_drive" pos="0.10 -0.03 0.10" euler="90 0 0"/>
              <body name="arm4_fore" pos="0.10 0 0.10">
                <joint name="theta43" class="arm_joint" axis="0 -1 0" range="-20 15"/>
                <geom class="arm_tube" fromto="0 0 0 0.14 0 -0.12" mass="0.092"/>
                <geom class="pad" pos="0.14 0 -0.12" zaxis="-0.832 0.555 0"/>
                <site name="pad_abdomen_right" pos="0.14 0 -0.12" zaxis="-0.832 0.555 0"/>
              </body>
            </body>
          </body>

          <!-- Upper universal joint at T12–L1 level: alpha3 (sagittal) then alpha4 (frontal). -->
          <body name="column_thoracic_cross" pos="0 0 0.20">
            <joint name="alpha3" class="column_joint" axis="0 1 0" range="-30 45"/>
            <geom type="box" size="0.025 0.025 0.02" mass="0.15"/>
            <geom class="column_drive" pos="-0.07 0 0" euler="0 90 0"/>  <!-- alpha4's drive -->

            <body name="column_thoracic_lower" pos="0 0 0">
              <joint name="alpha4" class="column_joint" axis="-1 0 0" range="-25 25"/>
              <geom class="column_tube" fromto="0 0 0.02 0 0 0.07" mass="0.06"/>
              <geom class="column_drive" pos="-0.05 0 0.05"/>  <!-- alpha5's drive (belt) -->

              <!-- Rotation about the column's own long axis. -->
              <body name="column_thoracic_link" pos="0 0 0.07">
                <joint name="alpha5" class="column_joint" axis="0 0 1" range="-30 30"/>
                <geom class="column_tube" fromto="0 0 0 0 0 0.25" mass="0.30"/>
                <!-- Shoulder yoke at z = 0.52 m, with the shoulder arms' yaw drives. -->
                <geom class="column_tube" fromto="0 -0.17 0.25 0 0.17 0.25" size="0.015" mass="0.25"/>
                <geom class="arm_drive" pos="0 0.17 0.22"/>
                <geom class="arm_drive" pos="0 -0.17 0.22"/>
                <!-- The skin's normal under the shoulder pads: the thorax turns with this link. -->
                <site name="pad_normal_shoulder_left" pos="0.19 0.17 0.18" zaxis="-1 0 0"/>
                <site name="pad_normal_shoulder_right" pos="0.19 -0.17 0.18" zaxis="-1 0 0"/>

                <!-- Arm 1: left shoulder (pad 0, on the front of the shoulder below the acromion,
                     facing back; its strap loops round the shoulder under the armpit, so that
                     the forward pull of flexion and the push of extension and rotation load it
                     along its normal). -->
                <body name="arm1_yaw" pos="0 0.17 0.25">
                  <joint name="theta11" class="arm_joint" axis="0 0 1" range="-45 45"/>
                  <geom class="arm_drive" pos="0 0.03 0.04" euler="90 0 0"/>
                  <body name="arm1_upper" pos="0 0 0.04">
                    <joint name="theta12" class="arm_joint" axis="0 -1 0" range="-45 85"/>
                    <geom class="arm_tube" fromto="0 0 0 0.16 0 0.08" mass="0.089"/>
                    <geom class="arm_drive" pos="0.16 0.03 0.08" euler="90 0 0"/>
                    <body name="arm1_fore" pos="0.16 0 0.08">
                      <joint name="theta13" class="arm_joint" axis="0 -1 0" range="-50 30"/>
                      <geom class="arm_tube" fromto="0 0 0 0.03 0 -0.19" mass="0.096"/>
                      <geom class="pad" pos="0.03 0 -0.19" zaxis="-1 0 0"/>
                      <site name="pad_shoulder_left" pos="0.03 0 -0.19" zaxis="-1 0 0"/>
                    </body>
                  </body>
                </body>

                <!-- Arm 2: right shoulder (pad 1). -->
                <body name="arm2_yaw" pos="0 -0.17 0.25">
                  <joint name="theta21" class="arm_joint" axis="0 0 1" range="-45 45"/>
                  <geom class="arm_drive" pos="0 -0.03 0.04" euler="90 0 0"/>
                  <body name="arm2_upper" pos="0 0 0.04">
                    <joint name="theta22" class="arm_joint" axis="0 -1 0" range="-45 85"/>
                    <geom class="arm_tube" fromto="0 0 0 0.16 0 0.08" mass="0.089"/>
                    <geom class="arm_drive" pos="0.16 -0.03 0.08" euler="90 0 0"/>
                    <body name="arm2_fore" pos="0.16 0 0.08">
                      <joint name="theta23" class="arm_joint" axis="0 -1 0" range="-50 30"/>
                      <geom class="arm_tube" fromto="0 0 0 0.03 0 -0.19" mass="0.096"/>
                      <geom class="pad" pos="0.03 0 -0.19" zaxis="-1 0 0"/>
                      <site name="pad_shoulder_right" pos="0.03 0 -0.19" zaxis="-1 0 0"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
