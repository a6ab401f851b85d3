<!--
  MICE model of the four-legged ant (task SafetyAntVelocity).
  Physics equal to Gymnasium's Ant-v4 model; see docs/tasks.md 2.4.
  Low density (5) geoms; the ankle ranges exclude 0, so joint limits act at qpos0.
  Rendering elements are left out.
-->
<mujoco model="mice_ant">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4"/>

  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom type="capsule" size="0.08" conaffinity="0" condim="3" density="5.0"
          friction="1 0.5 0.5" margin="0.01"/>
  </default>

  <worldbody>
    <!-- ground -->
    <geom name="floor" type="plane" size="40 40 40" condim="3" conaffinity="1"/>

    <!-- spherical torso on a free joint -->
    <body name="torso" pos="0 0 0.75">
      <joint name="root" type="free" limited="false" armature="0" damping="0" margin="0.01"/>
      <geom name="torso_geom" type="sphere" size="0.25"/>

      <!-- leg 1, direction (+x, +y) -->
      <body name="front_left_leg">
        <geom name="aux_1_geom" fromto="0 0 0  0.2 0.2 0"/>
        <body name="aux_1" pos="0.2 0.2 0">
          <joint name="hip_1" type="hinge" axis="0 0 1" range="-30 30"/>
          <geom name="left_leg_geom" fromto="0 0 0  0.2 0.2 0"/>
          <body pos="0.2 0.2 0">
            <joint name="ankle_1" type="hinge" axis="-1 1 0" range="30 70"/>
            <geom name="left_ankle_geom" fromto="0 0 0  0.4 0.4 0"/>
          </body>
        </body>
      </body>

      <!-- leg 2, direction (-x, +y) -->
      <body name="front_right_leg">
        <geom name="aux_2_geom" fromto="0 0 0  -0.2 0.2 0"/>
        <body name="aux_2" pos="-0.2 0.2 0">
          <joint name="hip_2" type="hinge" axis="0 0 1" range="-30 30"/>
          <geom name="right_leg_geom" fromto="0 0 0  -0.2 0.2 0"/>
          <body pos="-0.2 0.2 0">
            <joint name="ankle_2" type="hinge" axis="1 1 0" range="-70 -30"/>
            <geom name="right_ankle_geom" fromto="0 0 0  -0.4 0.4 0"/>
          </body>
        </body>
      </body>

      <!-- leg 3, direction (-x, -y) -->
      <body name="back_leg">
        <geom name="aux_3_geom" fromto="0 0 0  -0.2 -0.2 0"/>
        <body name="aux_3" pos="-0.2 -0.2 0">
          <joint name="hip_3" type="hinge" axis="0 0 1" range="-30 30"/>
          <geom name="back_leg_geom" fromto="0 0 0  -0.2 -0.2 0"/>
          <body pos="-0.2 -0.2 0">
            <joint name="ankle_3" type="hinge" axis="-1 1 0" range="-70 -30"/>
            <geom name="third_ankle_geom" fromto="0 0 0  -0.4 -0.4 0"/>
          </body>
        </body>
      </body>

      <!-- leg 4, direction (+x, -y) -->
      <body name="right_back_leg">
        <geom name="aux_4_geom" fromto="0 0 0  0.2 -0.2 0"/>
        <body name="aux_4" pos="0.2 -0.2 0">
          <joint name="hip_4" type="hinge" axis="0 0 1" range="-30 30"/>
          <geom name="rightback_leg_geom" fromto="0 0 0  0.2 -0.2 0"/>
          <body pos="0.2 -0.2 0">
            <joint name="ankle_4" type="hinge" axis="1 1 0" range="30 70"/>
            <geom name="fourth_ankle_geom" fromto="0 0 0  0.4 -0.4 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- torque motors, gear 150; note the order: leg 4 first, then legs 1 to 3 -->
  <actuator>
    <motor joint="hip_4" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_4" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_1" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_1" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_2" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_2" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_3" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_3" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
