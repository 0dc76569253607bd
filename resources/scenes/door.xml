<!--
  Door scene: a wall at x = 1.45 m with a 1.0 m opening and a hinged door, robot spawned at the origin
  facing +x. The hinge is on the robot's right (y = -0.47); the lever handle is on the robot-side face,
  1.0 m high, 0.8 m from the hinge, its lever pointing towards the hinge; pressing it down is +q_handle.
  The hinge axis below makes a push door (opens away from the robot); scene.py flips it for a pull door.
  door_latch holds the hinge at 0 until the handle is pressed past the unlock threshold (A.1 "Door Model");
  the env then deactivates it for the rest of the episode. Spring, damping and the constant torque of
  eq. (4) are set per env at reset (Table 3).
-->
<mujoco model="door_scene">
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
    <geom name="wall_left" type="box" pos="1.5 1.75 1.1" size="0.05 1.25 1.1" rgba="0.9 0.9 0.85 1"/>
    <geom name="wall_right" type="box" pos="1.5 -1.75 1.1" size="0.05 1.25 1.1" rgba="0.9 0.9 0.85 1"/>
    <body name="door" pos="1.5 -0.47 0">
      <joint name="door_hinge" type="hinge" axis="0 0 -1" range="0 2.4" limited="true" armature="0.1"/>
      <geom name="door_panel" type="box" pos="0 0.47 1.01" size="0.02 0.46 1.0" mass="15" rgba="0.55 0.35 0.2 1"/>
      <!-- The lever stands 60 mm off the door face (its axis; 46 mm clear behind it), as residential lever
           handles do: room for a 24 mm hook between lever and door. -->
      <body name="door_handle" pos="-0.07 0.8 1.0">
        <joint name="door_handle_joint" type="hinge" axis="1 0 0" range="0 0.8" limited="true" armature="0.002"/>
        <geom name="handle_shaft" type="capsule" fromto="0.05 0 0 -0.01 0 0" size="0.012" mass="0.1" rgba="0.75 0.75 0.78 1"/>
        <geom name="handle_lever" type="capsule" fromto="-0.01 0 0 -0.01 -0.13 0" size="0.014" mass="0.2" rgba="0.75 0.75 0.78 1"/>
        <site name="handle_marker" pos="0 0 0" size="0.02" rgba="1 0.5 0 1"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint name="door_latch" joint1="door_hinge" polycoef="0 0 0 0 0" solref="0.01 1"/>
  </equality>
  <sensor>
    <jointpos name="q_hinge" joint="door_hinge"/>
  </sensor>
</mujoco>
