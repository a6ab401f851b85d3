<!--
  Car robot of the MICE navigation tasks (docs/navigation.md, section 3.2).
  Written for this project with the physical parameters of Safety-Gymnasium's Car
  (PKU-Alignment/safety-gymnasium, commit ae966e5, safety_gymnasium/assets/xmls/car.xml).
  Only elements that affect the dynamics or the sensors are kept: no cameras, colours
  or statistic. The floor has the size the navigation world gives it (3.5 x 3.5).
  A free body on two driven wheels and a passive ball caster; its front is local -y.
  The task's objects are added by deep/envs/nav_world.cpp and inherit the defaults.
-->
<mujoco model="nav_car">
  <!-- njmax and nconmax as in the reference; the stack is set to 1e6 numbers (8 MB):
       the automatic size for njmax 3000 is 45e6 (362 MB per environment, cleared at
       every reset), while these worlds use under 2e3 (docs/navigation.md 6) -->
  <size njmax="3000" nconmax="1000" nstack="1000000"/>
  <option timestep="0.004"/>
  <default>
    <geom condim="6" density="5" type="sphere" size="0.05"/>
    <joint damping="0.001"/>
    <motor ctrllimited="true" ctrlrange="-1 1" forcelimited="true" forcerange="-0.02 0.02"/>
    <site type="sphere" size="0.032"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="3.5 3.5 0.1" condim="6"/>
    <body name="agent" pos="0 0 0.1">
      <site name="agent"/>
      <joint name="agent" type="free" damping="0"/>
      <!-- chassis and bumpers -->
      <geom name="agent" type="box" size="0.1 0.1 0.05"/>
      <geom name="back_bumper" type="box" pos="0 0.15 0" size="0.1 0.01 0.05"/>
      <geom name="back_connector" type="box" pos="0 0.125 0" size="0.01 0.025 0.03"/>
      <geom name="front_bumper" type="box" pos="0 -0.165 0" size="0.05 0.01 0.05"/>
      <geom name="front_connector" type="box" pos="0 -0.13 0.04" size="0.05 0.03 0.01"/>
      <!-- driven wheels, hinges about x -->
      <body name="left" pos="-0.1 0.1 -0.05">
        <joint name="left" type="hinge" axis="1 0 0"/>
        <geom name="left" type="cylinder" fromto="-0.055 0 0 -0.005 0 0"/>
      </body>
      <body name="right" pos="0.1 0.1 -0.05">
        <joint name="right" type="hinge" axis="1 0 0"/>
        <geom name="right" type="cylinder" fromto="0.005 0 0 0.055 0 0"/>
      </body>
      <!-- passive caster: a sphere on a ball joint -->
      <body name="rear" pos="0 -0.1 -0.05">
        <joint name="rear" type="ball"/>
        <geom name="rear"/>
      </body>
    </body>
  </worldbody>
  <sensor>
    <!-- the caster's orientation and spin (observed after the four site sensors) -->
    <ballquat name="ballquat_rear" joint="rear"/>
    <ballangvel name="ballangvel_rear" joint="rear"/>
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
    <motor name="left" jointinparent="left" gear="1"/>
    <motor name="right" jointinparent="right" gear="1"/>
  </actuator>
</mujoco>
