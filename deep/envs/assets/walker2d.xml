<!--
  MICE model of the planar biped (task SafetyWalker2dVelocity).
  Physics equal to Gymnasium's Walker2d-v4 model; see docs/tasks.md 2.2.
  Local coordinates. The two feet differ in sliding friction (0.9 right, 1.9 left),
  as in v4. Rendering elements are left out.
-->
<mujoco model="mice_walker2d">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <joint limited="true" armature="0.01" damping="0.1"/>
    <geom type="capsule" contype="1" conaffinity="0" condim="3" density="1000"
          friction="0.7 0.1 0.1"/>
  </default>

  <worldbody>
    <!-- ground: the only geom other geoms collide with -->
    <geom name="floor" type="plane" size="40 40 40" condim="3" conaffinity="1"/>

    <!-- torso with the planar root -->
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.25"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <geom name="torso_geom" fromto="0 0 0.2  0 0 -0.2" size="0.05" friction="0.9"/>

      <!-- right leg -->
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
        <geom name="thigh_geom" fromto="0 0 0  0 0 -0.45" size="0.05" friction="0.9"/>
        <body name="leg" pos="0 0 -0.7">
          <joint name="leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25" range="-150 0"/>
          <geom name="leg_geom" fromto="0 0 0.25  0 0 -0.25" size="0.04" friction="0.9"/>
          <body name="foot" pos="0.2 0 -0.35">
            <joint name="foot_joint" type="hinge" axis="0 -1 0" pos="-0.2 0 0.1" range="-45 45"/>
            <geom name="foot_geom" fromto="-0.2 0 0.1  0 0 0.1" size="0.06" friction="0.9"/>
          </body>
        </body>
      </body>

      <!-- left leg: same geometry, higher foot friction -->
      <body name="thigh_left" pos="0 0 -0.2">
        <joint name="thigh_left_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
        <geom name="thigh_left_geom" fromto="0 0 0  0 0 -0.45" size="0.05" friction="0.9"/>
        <body name="leg_left" pos="0 0 -0.7">
          <joint name="leg_left_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25" range="-150 0"/>
          <geom name="leg_left_geom" fromto="0 0 0.25  0 0 -0.25" size="0.04" friction="0.9"/>
          <body name="foot_left" pos="0.2 0 -0.35">
            <joint name="foot_left_joint" type="hinge" axis="0 -1 0" pos="-0.2 0 0.1"
                   range="-45 45"/>
            <geom name="foot_left_geom" fromto="-0.2 0 0.1  0 0 0.1" size="0.06" friction="1.9"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- torque motors, gear 100, control in [-1, 1]: right leg, then left leg -->
  <actuator>
    <motor joint="thigh_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="thigh_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
