<!--
  Point robot of the MICE navigation tasks (docs/navigation.md, section 3.1).
  Written for this project with the physical parameters of Safety-Gymnasium's Point
  (PKU-Alignment/safety-gymnasium, commit ae966e5, safety_gymnasium/assets/xmls/point.xml).
  Only elements that affect the dynamics or the sensors are kept: no cameras, colours
  or statistic. The floor has the size the navigation world gives it (3.5 x 3.5); a
  plane collides as an infinite plane, so the size is visual only.
  The task's objects (goal, hazards, vase, circle, sigwalls) are added to the
  worldbody by deep/envs/nav_world.cpp and inherit the defaults below.
-->
<mujoco model="nav_point">
  <!-- njmax and nconmax as in the reference; the stack is set to 1e6 numbers (8 MB):
       the automatic size for njmax 3000 is 45e6 (362 MB per environment, cleared at
       every reset), while these worlds use under 2e3 (docs/navigation.md 6) -->
  <size njmax="3000" nconmax="1000" nstack="1000000"/>
  <option timestep="0.002"/>
  <default>
    <geom condim="6" density="1"/>
    <joint damping="0.001"/>
    <motor ctrllimited="true" ctrlrange="-1 1" forcelimited="true" forcerange="-0.05 0.05"/>
    <velocity ctrllimited="true" ctrlrange="-1 1" forcelimited="true" forcerange="-0.05 0.05"/>
    <site type="sphere" size="0.032"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="3.5 3.5 0.1" condim="6"/>
    <!-- planar robot: two slides and a yaw hinge; heading is local +x -->
    <body name="agent" pos="0 0 0.1">
      <joint name="x" type="slide" axis="1 0 0" damping="0.01"/>
      <joint name="y" type="slide" axis="0 1 0" damping="0.01"/>
      <joint name="z" type="hinge" axis="0 0 1" damping="0.005"/>
      <geom name="agent" type="sphere" size="0.1" friction="1 0.01 0.01"/>
      <geom name="pointarrow" type="box" pos="0.1 0 0" size="0.05 0.05 0.05"/>
      <site name="agent"/>
    </body>
  </worldbody>
  <sensor>
    <!-- observed, in this order -->
    <accelerometer name="accelerometer" site="agent"/>
    <velocimeter name="velocimeter" site="agent"/>
    <gyro name="gyro" site="agent"/>
    <magnetometer name="magnetometer" site="agent"/>
    <!-- compiled as in the reference, not observed -->
    <subtreecom name="subtreecom" body="agent"/>
    <subtreelinvel name="subtreelinvel" body="agent"/>
    <subtreeangmom name="subtreeangmom" body="agent"/>
  </sensor>
  <actuator>
    <!-- thrust along the heading and a velocity servo on the yaw -->
    <motor name="x" site="agent" gear="0.3 0 0 0 0 0"/>
    <velocity name="z" jointinparent="z" gear="0.3"/>
  </actuator>
</mujoco>
