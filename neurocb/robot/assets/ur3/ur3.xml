<!--
UR3 (CB3) written from Universal Robots' published DH parameters and link masses (docs/model.md §9).
Each link body's frame is the standard-DH frame i-1 rotated by its joint angle: link i+1 sits at
(a_i, 0, d_i) in link i, turned by alpha_i about x. The flange body is DH frame 6.
A 0.15 m tool on the flange carries a red, matte, slightly emissive marker disk on the side that
faces world +z when wrist_2 = -90 deg and wrist_3 = 0 deg (the pose both scenes hold).
Each joint has an integrated-velocity servo: the command is the speed of a position setpoint
(clamped to UR3's 180 deg/s, 360 deg/s for the wrists), so joints track commanded velocities and
hold their pose without drift; the world narrows actrange to the task range.
-->
<mujoco model="ur3">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="ur3">
      <joint axis="0 0 1" range="-6.283185307179586 6.283185307179586" armature="0.1" damping="0.5"/>
      <geom type="capsule" contype="0" conaffinity="0" group="1" material="link"/>
      <site group="4"/>
      <intvelocity kp="10000" kv="150" ctrlrange="-3.141592653589793 3.141592653589793"
                   actrange="-6.283185307179586 6.283185307179586"/>
      <default class="ur3_wrist">
        <intvelocity ctrlrange="-6.283185307179586 6.283185307179586"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="link" rgba="0.72 0.72 0.74 1" specular="0.2"/>
    <material name="joint" rgba="0.32 0.33 0.35 1" specular="0.2"/>
    <material name="tool" rgba="0.2 0.2 0.2 1" specular="0"/>
    <material name="marker" rgba="1 0 0 1" emission="0.35" specular="0" shininess="0" reflectance="0"/>
  </asset>

  <worldbody>
    <body name="base" childclass="ur3" pos="0 0 0.4" xyaxes="1 0 0 0 0 -1">
      <geom name="base_geom" type="cylinder" size="0.045 0.02" pos="0 0 0.02" material="joint"/>
      <body name="shoulder_link" gravcomp="1">
        <joint name="shoulder_pan"/>
        <inertial pos="0 0 0.07595" mass="2.0" diaginertia="0.004858 0.004858 0.002025"/>
        <geom name="shoulder_geom" size="0.045" fromto="0 0 0.04 0 0 0.1519"/>
        <body name="upper_arm_link" gravcomp="1" pos="0 0 0.1519" quat="0.7071067811865476 0.7071067811865476 0 0">
          <joint name="shoulder_lift"/>
          <inertial pos="-0.121825 0 0" mass="3.42" diaginertia="0.002736 0.01829 0.01829"/>
          <geom name="shoulder_joint_geom" type="cylinder" size="0.047 0.045" material="joint"/>
          <geom name="upper_arm_geom" size="0.04" fromto="0 0 0 -0.24365 0 0"/>
          <body name="forearm_link" gravcomp="1" pos="-0.24365 0 0">
            <joint name="elbow"/>
            <inertial pos="-0.106625 0 0" mass="1.26" diaginertia="0.000567 0.005059 0.005059"/>
            <geom name="elbow_joint_geom" type="cylinder" size="0.038 0.04" material="joint"/>
            <geom name="forearm_geom" size="0.03" fromto="0 0 0 -0.21325 0 0"/>
            <body name="wrist_1_link" gravcomp="1" pos="-0.21325 0 0">
              <joint name="wrist_1"/>
              <inertial pos="0 0 0.056175" mass="0.8" diaginertia="0.0010215 0.0010215 0.00036"/>
              <geom name="wrist_1_geom" size="0.03" fromto="0 0 0 0 0 0.11235" material="joint"/>
              <body name="wrist_2_link" gravcomp="1" pos="0 0 0.11235" quat="0.7071067811865476 0.7071067811865476 0 0">
                <joint name="wrist_2"/>
                <inertial pos="0 0 0.042675" mass="0.8" diaginertia="0.00066564 0.00066564 0.00036"/>
                <geom name="wrist_2_geom" size="0.03" fromto="0 0 0 0 0 0.08535" material="joint"/>
                <body name="wrist_3_link" gravcomp="1" pos="0 0 0.08535" quat="0.7071067811865476 -0.7071067811865476 0 0">
                  <joint name="wrist_3"/>
                  <inertial pos="0 0 0.04095" mass="0.35" diaginertia="0.00027439 0.00027439 0.0001575"/>
                  <geom name="wrist_3_geom" size="0.028" fromto="0 0 0 0 0 0.0819" material="joint"/>
                  <body name="flange" gravcomp="1" pos="0 0 0.0819">
                    <site name="flange" size="0.005"/>
                    <body name="tool" gravcomp="1">
                      <inertial pos="0 0 0.075" mass="0.1" diaginertia="0.0001911 0.0001911 0.0000072"/>
                      <geom name="tool_geom" size="0.012" fromto="0 0 0 0 0 0.15" material="tool"/>
                      <geom name="marker_geom" type="cylinder" size="0.015 0.0005" pos="-0.0125 0 0.15"
                            quat="0.7071067811865476 0 -0.7071067811865476 0" material="marker"/>
                      <site name="marker" pos="-0.013 0 0.15" size="0.004"/>
                      <site name="grip" pos="0 0 0.162" size="0.004"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <intvelocity name="servo_shoulder_pan" class="ur3" joint="shoulder_pan"/>
    <intvelocity name="servo_shoulder_lift" class="ur3" joint="shoulder_lift"/>
    <intvelocity name="servo_elbow" class="ur3" joint="elbow"/>
    <intvelocity name="servo_wrist_1" class="ur3_wrist" joint="wrist_1"/>
    <intvelocity name="servo_wrist_2" class="ur3_wrist" joint="wrist_2"/>
    <intvelocity name="servo_wrist_3" class="ur3_wrist" joint="wrist_3"/>
  </actuator>
</mujoco>
