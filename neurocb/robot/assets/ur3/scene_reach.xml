<!--
End-effector scene (docs/model.md §9): the UR3 hangs on a wall with its base axis horizontal, so the
shoulder-lift, elbow and wrist-1 axes are vertical and the marker moves in a horizontal plane,
seen by a camera straight above (the paper's "camera on top").
-->
<mujoco model="ur3_reach">
  <include file="ur3.xml"/>
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81"/>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <material name="floor" rgba="0.55 0.55 0.52 1" specular="0"/>
    <material name="wall" rgba="0.8 0.8 0.78 1" specular="0"/>
  </asset>
  <worldbody>
    <!-- Scenery (floor and wall mount) stays in geom group 0, which the camera's measured frames leave out
         (camera.hidden_geom_groups); anything that can colour or hide the target goes in 1-2. -->
    <light name="top" pos="0.3 0.1 2.0" dir="0 0 -1" directional="true" castshadow="false" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="2 2 0.01" material="floor" contype="0" conaffinity="0"/>
    <geom name="mount" type="box" size="0.08 0.01 0.08" pos="0 -0.01 0.4" material="wall" contype="0" conaffinity="0"/>
    <camera name="overhead" pos="0.29 0.09 1.04" xyaxes="1 0 0 0 1 0" fovy="45"/>
  </worldbody>
</mujoco>
