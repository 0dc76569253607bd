<!--
  Example scene (docs/env.md "Adding a task"): the robot on an empty floor and a target marker, which the
  env moves to each episode's drawn target position (randomization.target_pos). The marker is visual only.
-->
<mujoco model="reach_target_scene">
  <compiler angle="radian"/>
  <option timestep="0.005" integrator="implicitfast" cone="pyramidal"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.82" rgb2="0.72 0.72 0.72" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>
  <include file="../robots/wheeled_quadruped.xml"/>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="10 10 0.1" material="grid" friction="0.75 0.005 0.0001"/>
    <body name="target" pos="0.8 0 0.6">
      <site name="target" size="0.05" rgba="1 0.5 0 0.8"/>
    </body>
  </worldbody>
</mujoco>
