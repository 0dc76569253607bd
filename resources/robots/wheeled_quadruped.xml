<!--
  Wheeled-legged quadruped of the ANYmal-C-with-wheels class, built from primitive geoms.
  Mass: base 22 kg, per leg hip 2.8 + thigh 3.1 + shank 0.8 + wheel 1.8 kg -> 56 kg in all.
  Base frame: x forward, y left, z up (quadruped stance). In biped stance x points up and the
  belly (-z) faces forward, so the camera sits on the belly near the front end (see head_camera).
  Actuators are torque motors: the PD law and the DC-motor torque-speed envelope run in
  curiosity_rl/envs/motor.py at the physics rate, with gains and limits from the task YAML.
-->
<mujoco model="wheeled_quadruped">
  <compiler angle="radian"/>
  <default>
    <default class="robot">
      <geom contype="1" conaffinity="1" condim="3" friction="0.75 0.005 0.0001" rgba="0.85 0.45 0.1 1"/>
      <joint damping="1.0" armature="0.06" limited="true"/>
      <default class="haa"><joint/></default>
      <default class="hfe"><joint range="-2.6 2.6"/></default>
      <default class="kfe"><joint/></default>
      <default class="wheel">
        <joint limited="false" damping="0.1" armature="0.03"/>
        <geom type="cylinder" size="0.1" mass="1.8" rgba="0.15 0.15 0.15 1"/>
      </default>
      <default class="hip"><geom type="capsule" size="0.06" mass="2.8"/></default>
      <default class="thigh"><geom type="capsule" size="0.04" mass="3.1"/></default>
      <default class="shank"><geom type="capsule" size="0.03" mass="0.8" rgba="0.3 0.3 0.3 1"/></default>
      <default class="leg_motor"><motor ctrlrange="-80 80" ctrllimited="true"/></default>
      <default class="wheel_motor"><motor ctrlrange="-20 20" ctrllimited="true"/></default>
    </default>
  </default>
  <worldbody>
    <body name="base" pos="0 0 0.66" childclass="robot">
      <freejoint name="base_free"/>
      <geom name="base_geom" type="box" size="0.27 0.13 0.09" mass="22"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <!-- On the belly near the front end, looking along -z_base tilted 15 deg towards -x_base:
           in biped stance that is forward and 15 deg below the horizon, towards a handle at ~1 m. -->
      <camera name="head_camera" pos="0.22 0 -0.095" xyaxes="0 -1 0 0.965926 0 -0.258819" fovy="58"/>
      <site name="camera" pos="0.22 0 -0.095" xyaxes="0 -1 0 0.965926 0 -0.258819" size="0.015" rgba="0 1 0 1"/>
      <body name="LF_HIP" pos="0.300 0.104 0">
        <joint name="LF_HAA" class="haa" axis="1 0 0" range="-0.72 0.49"/>
        <geom name="LF_HIP_geom" class="hip" fromto="0 0 0 0.060 0 0"/>
        <body name="LF_THIGH" pos="0.060 0.070 0">
          <joint name="LF_HFE" class="hfe" axis="0 1 0"/>
          <geom name="LF_THIGH_geom" class="thigh" fromto="0 0 0 0 0 -0.3"/>
          <body name="LF_SHANK" pos="0 0.040 -0.3">
            <joint name="LF_KFE" class="kfe" axis="0 1 0" range="-2.8 0.5"/>
            <geom name="LF_SHANK_geom" class="shank" fromto="0 0 0 0 0 -0.3"/>
            <body name="LF_WHEEL" pos="0 0.045 -0.3">
              <joint name="LF_WHEEL_joint" class="wheel" axis="0 1 0"/>
              <geom name="LF_WHEEL_geom" class="wheel" fromto="0 -0.02 0 0 0.02 0"/>
              <site name="LF_WHEEL_site" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RF_HIP" pos="0.300 -0.104 0">
        <joint name="RF_HAA" class="haa" axis="1 0 0" range="-0.49 0.72"/>
        <geom name="RF_HIP_geom" class="hip" fromto="0 0 0 0.060 0 0"/>
        <body name="RF_THIGH" pos="0.060 -0.070 0">
          <joint name="RF_HFE" class="hfe" axis="0 1 0"/>
          <geom name="RF_THIGH_geom" class="thigh" fromto="0 0 0 0 0 -0.3"/>
          <body name="RF_SHANK" pos="0 -0.040 -0.3">
            <joint name="RF_KFE" class="kfe" axis="0 1 0" range="-2.8 0.5"/>
            <geom name="RF_SHANK_geom" class="shank" fromto="0 0 0 0 0 -0.3"/>
            <body name="RF_WHEEL" pos="0 -0.045 -0.3">
              <joint name="RF_WHEEL_joint" class="wheel" axis="0 1 0"/>
              <geom name="RF_WHEEL_geom" class="wheel" fromto="0 -0.02 0 0 0.02 0"/>
              <site name="RF_WHEEL_site" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="LH_HIP" pos="-0.300 0.104 0">
        <joint name="LH_HAA" class="haa" axis="1 0 0" range="-0.72 0.49"/>
        <geom name="LH_HIP_geom" class="hip" fromto="0 0 0 -0.060 0 0"/>
        <body name="LH_THIGH" pos="-0.060 0.070 0">
          <joint name="LH_HFE" class="hfe" axis="0 1 0"/>
          <geom name="LH_THIGH_geom" class="thigh" fromto="0 0 0 0 0 -0.3"/>
          <body name="LH_SHANK" pos="0 0.040 -0.3">
            <joint name="LH_KFE" class="kfe" axis="0 1 0" range="-0.5 2.8"/>
            <geom name="LH_SHANK_geom" class="shank" fromto="0 0 0 0 0 -0.3"/>
            <body name="LH_WHEEL" pos="0 0.045 -0.3">
              <joint name="LH_WHEEL_joint" class="wheel" axis="0 1 0"/>
              <geom name="LH_WHEEL_geom" class="wheel" fromto="0 -0.02 0 0 0.02 0"/>
              <site name="LH_WHEEL_site" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RH_HIP" pos="-0.300 -0.104 0">
        <joint name="RH_HAA" class="haa" axis="1 0 0" range="-0.49 0.72"/>
        <geom name="RH_HIP_geom" class="hip" fromto="0 0 0 -0.060 0 0"/>
        <body name="RH_THIGH" pos="-0.060 -0.070 0">
          <joint name="RH_HFE" class="hfe" axis="0 1 0"/>
          <geom name="RH_THIGH_geom" class="thigh" fromto="0 0 0 0 0 -0.3"/>
          <body name="RH_SHANK" pos="0 -0.040 -0.3">
            <joint name="RH_KFE" class="kfe" axis="0 1 0" range="-0.5 2.8"/>
            <geom name="RH_SHANK_geom" class="shank" fromto="0 0 0 0 0 -0.3"/>
            <body name="RH_WHEEL" pos="0 -0.045 -0.3">
              <joint name="RH_WHEEL_joint" class="wheel" axis="0 1 0"/>
              <geom name="RH_WHEEL_geom" class="wheel" fromto="0 -0.02 0 0 0.02 0"/>
              <site name="RH_WHEEL_site" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <!-- The primitive thigh capsules sit next to the base box at the hip: without these excludes any
       adduction would count as a collision, which on the real robot's shaped shells it is not. -->
  <contact>
    <exclude body1="base" body2="LF_THIGH"/>
    <exclude body1="base" body2="RF_THIGH"/>
    <exclude body1="base" body2="LH_THIGH"/>
    <exclude body1="base" body2="RH_THIGH"/>
  </contact>
  <actuator>
    <motor name="LF_HAA" joint="LF_HAA" class="leg_motor"/>
    <motor name="LF_HFE" joint="LF_HFE" class="leg_motor"/>
    <motor name="LF_KFE" joint="LF_KFE" class="leg_motor"/>
    <motor name="RF_HAA" joint="RF_HAA" class="leg_motor"/>
    <motor name="RF_HFE" joint="RF_HFE" class="leg_motor"/>
    <motor name="RF_KFE" joint="RF_KFE" class="leg_motor"/>
    <motor name="LH_HAA" joint="LH_HAA" class="leg_motor"/>
    <motor name="LH_HFE" joint="LH_HFE" class="leg_motor"/>
    <motor name="LH_KFE" joint="LH_KFE" class="leg_motor"/>
    <motor name="RH_HAA" joint="RH_HAA" class="leg_motor"/>
    <motor name="RH_HFE" joint="RH_HFE" class="leg_motor"/>
    <motor name="RH_KFE" joint="RH_KFE" class="leg_motor"/>
    <motor name="LF_WHEEL" joint="LF_WHEEL_joint" class="wheel_motor"/>
    <motor name="RF_WHEEL" joint="RF_WHEEL_joint" class="wheel_motor"/>
    <motor name="LH_WHEEL" joint="LH_WHEEL_joint" class="wheel_motor"/>
    <motor name="RH_WHEEL" joint="RH_WHEEL_joint" class="wheel_motor"/>
  </actuator>
  <sensor>
    <contact name="contact_base" body1="base" data="found"/>
    <contact name="contact_LF_HIP" body1="LF_HIP" data="found"/>
    <contact name="contact_LF_THIGH" body1="LF_THIGH" data="found"/>
    <contact name="contact_LF_SHANK" body1="LF_SHANK" data="found"/>
    <contact name="contact_RF_HIP" body1="RF_HIP" data="found"/>
    <contact name="contact_RF_THIGH" body1="RF_THIGH" data="found"/>
    <contact name="contact_RF_SHANK" body1="RF_SHANK" data="found"/>
    <contact name="contact_LH_HIP" body1="LH_HIP" data="found"/>
    <contact name="contact_LH_THIGH" body1="LH_THIGH" data="found"/>
    <contact name="contact_LH_SHANK" body1="LH_SHANK" data="found"/>
    <contact name="contact_RH_HIP" body1="RH_HIP" data="found"/>
    <contact name="contact_RH_THIGH" body1="RH_THIGH" data="found"/>
    <contact name="contact_RH_SHANK" body1="RH_SHANK" data="found"/>
  </sensor>
</mujoco>
