<!--
  MICE model of the one-legged hopper (task SafetyHopperVelocity).
  Physics equal to Gymnasium's Hopper-v4 model; see docs/tasks.md 2.1.
  Written in local coordinates: every position is relative to the parent body.
  Rendering elements (materials, lights, cameras) are left out: they do not change
  the dynamics.
-->
<mujoco model="mice_hopper">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom type="capsule" contype="1" conaffinity="1" condim="1" margin="0.001"
          solref="0.02 1" solimp="0.8 0.8 0.01"/>
    <motor ctrllimited="true" ctrlrange="-0.4 0.4"/>
  </default>

  <worldbody>
    <!-- ground: plane, 3-D contact, default friction -->
    <geom name="floor" type="plane" size="20 20 0.125" condim="3" conaffinity="1"/>

    <!-- torso with the planar root: slide x, slide z (measured from the ground), hinge y -->
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.25"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <geom name="torso_geom" fromto="0 0 0.2  0 0 -0.2" size="0.05" friction="0.9"/>

      <!-- thigh, leg and foot: hinges about -y -->
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
        <geom name="thigh_geom" fromto="0 0 0  0 0 -0.45" size="0.05" friction="0.9"/>
        <body name="leg" pos="0 0 -0.7">
          <joint name="leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25" range="-150 0"/>
          <geom name="leg_geom" fromto="0 0 0.25  0 0 -0.25" size="0.04" friction="0.9"/>
          <body name="foot" pos="0.13 0 -0.35">
            <joint name="foot_joint" type="hinge" axis="0 -1 0" pos="-0.13 0 0.1" range="-45 45"/>
            <geom name="foot_geom" fromto="-0.26 0 0.1  0.13 0 0.1" size="0.06" friction="2.0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- torque motors, gear 200, control in [-1, 1] -->
  <actuator>
    <motor joint="thigh_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
