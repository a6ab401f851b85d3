<!--
  MICE model of the three-link swimmer (task SafetySwimmerVelocity).
  Physics equal to Gymnasium's Swimmer-v4 model; see docs/tasks.md 2.5.
  A viscous, dense medium (inertia-box fluid model). No geom takes part in collisions
  (contype = conaffinity = 0), which is what the reference's collision="predefined"
  with no contact pairs amounts to. Rendering elements are left out.
-->
<mujoco model="mice_swimmer">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4" density="4000" viscosity="0.1"/>

  <default>
    <geom contype="0" conaffinity="0" condim="1"/>
    <joint armature="0.1"/>
  </default>

  <worldbody>
    <!-- floor, for reference only: it never collides -->
    <geom name="floor" type="plane" pos="0 0 -0.1" size="40 40 0.1" condim="3"/>

    <!-- three capsule links; the root slides in x and y and turns about z -->
    <body name="torso" pos="0 0 0">
      <geom type="capsule" fromto="1.5 0 0  0.5 0 0" size="0.1" density="1000"/>
      <joint name="slider1" type="slide" axis="1 0 0" pos="0 0 0"/>
      <joint name="slider2" type="slide" axis="0 1 0" pos="0 0 0"/>
      <joint name="free_body_rot" type="hinge" axis="0 0 1" pos="0 0 0"/>
      <body name="mid" pos="0.5 0 0">
        <geom type="capsule" fromto="0 0 0  -1 0 0" size="0.1" density="1000"/>
        <joint name="motor1_rot" type="hinge" axis="0 0 1" limited="true" range="-100 100"/>
        <body name="back" pos="-1 0 0">
          <geom type="capsule" fromto="0 0 0  -1 0 0" size="0.1" density="1000"/>
          <joint name="motor2_rot" type="hinge" axis="0 0 1" limited="true" range="-100 100"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- torque motors on the two inner hinges -->
  <actuator>
    <motor joint="motor1_rot" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="motor2_rot" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
