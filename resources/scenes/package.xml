<!--
  Package scene: a table (top at 0.72 m) in front of the robot, a box package on it, and an open bin
  on the robot's right of the table. The robot spawns at the origin facing +x. The bin's site marks the
  centre of its floor; S_bin ("in and above the bin", eq. 3) is the bin's inner footprint up to a height
  set in the YAML.
-->
<mujoco model="package_scene">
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
    <body name="table" pos="1.25 0 0">
      <geom name="table_top" type="box" pos="0 0 0.70" size="0.3 0.4 0.02" rgba="0.6 0.45 0.3 1"/>
      <geom name="table_leg1" type="box" pos="0.26 0.36 0.34" size="0.025 0.025 0.34" rgba="0.5 0.4 0.3 1"/>
      <geom name="table_leg2" type="box" pos="0.26 -0.36 0.34" size="0.025 0.025 0.34" rgba="0.5 0.4 0.3 1"/>
      <geom name="table_leg3" type="box" pos="-0.26 0.36 0.34" size="0.025 0.025 0.34" rgba="0.5 0.4 0.3 1"/>
      <geom name="table_leg4" type="box" pos="-0.26 -0.36 0.34" size="0.025 0.025 0.34" rgba="0.5 0.4 0.3 1"/>
      <site name="table_site" pos="0 0 0.72" size="0.02"/>
    </body>
    <body name="bin" pos="1.2 -0.8 0">
      <geom name="bin_floor" type="box" pos="0 0 0.01" size="0.28 0.28 0.01" rgba="0.2 0.4 0.25 1"/>
      <geom name="bin_wall_front" type="box" pos="-0.27 0 0.2" size="0.01 0.28 0.2" rgba="0.2 0.4 0.25 1"/>
      <geom name="bin_wall_back" type="box" pos="0.27 0 0.2" size="0.01 0.28 0.2" rgba="0.2 0.4 0.25 1"/>
      <geom name="bin_wall_left" type="box" pos="0 0.27 0.2" size="0.28 0.01 0.2" rgba="0.2 0.4 0.25 1"/>
      <geom name="bin_wall_right" type="box" pos="0 -0.27 0.2" size="0.28 0.01 0.2" rgba="0.2 0.4 0.25 1"/>
      <site name="bin_site" pos="0 0 0.02" size="0.02"/>
    </body>
    <!--
      Issue 12 (docs/results/package.md, section 2): the package is 0.2 x 0.46 x 0.2 m (half-sizes 0.1 0.23 0.1;
      the paper gives only its mass, Table 3) and neither it nor table_top has a margin or gap. Before, it was
      0.3 m wide and both geoms had margin="0.01" gap="0.01": in MuJoCo 4.0.1 the pair's margins add (0.02) and
      the gaps are not subtracted, so the package rested 19.9 mm above the table (z 0.8399 instead of 0.82) and
      contacts with it (the env's contact sensors included) acted from 1 cm away. On the 0.3 m package the front
      shanks (55 mm past the wheels' inner faces) force the wheel rims onto its top edges and a scripted grab
      fails (benchmarks/package_probe.py, old-package what-if: 0/20 Table 3 draws); at 0.46 m, 1.8 cm less than
      the wheels' inner faces at HAA = 0, the wheel faces press its sides flat and the script delivers it at the
      Table 3 means and in 9/20 draws. Its centre, 0.82, is the table top's surface (table z 0 + top at 0.70
      + half-height 0.02 = 0.72) plus the half-height 0.1; it settles at 0.8199 (0.1 mm contact penetration).
    -->
    <body name="package" pos="1.1 0 0.82">
      <freejoint name="package_free"/>
      <geom name="package_geom" type="box" size="0.1 0.23 0.1" mass="1.375" rgba="0.8 0.7 0.45 1"/>
      <site name="package_site" size="0.02"/>
      <site name="package_left" pos="0 0.23 0" size="0.015"/>
      <site name="package_right" pos="0 -0.23 0" size="0.015"/>
    </body>
  </worldbody>
  <sensor>
    <!-- Termination (A.1): the package must touch the table or a front wheel unless it is near the bin. -->
    <contact name="package_table" body1="package" body2="table" data="found"/>
    <contact name="package_LF_wheel" body1="package" body2="LF_WHEEL" data="found"/>
    <contact name="package_RF_wheel" body1="package" body2="RF_WHEEL" data="found"/>
    <!-- Table 1 "table contact force": net force of the whole robot on the table. -->
    <contact name="robot_table_force" subtree1="base" body2="table" data="force" reduce="netforce"/>
  </sensor>
</mujoco>
