<!--
Deformable scene (docs/model.md §9, §10; docs/robot.md, "Deformable object"): the wall-mounted UR3 of
scene_reach.xml holds one end of a slack blue cord, the other end clamped in a post. The cord is a
silicone-rubber cord 12 mm thick and 0.45 m long (flexcomp dim 1, 13 points): density 1150 kg/m^3
(0.0585 kg), Young's modulus 1.5 MPa, Poisson 0.49, Rayleigh damping 0.05 s (elasticity: bending;
edges held at their length by equality constraints, the cord barely stretches under its own weight).
Over the elbow/wrist-1 ranges the grip stays 0.285-0.371 m from the post, so the cord always hangs
(its lowest point about 13 cm below the grip) and its centroid is not halfway between post and grip: points 0-1 are
pinned (the cord leaves the post horizontally) and the last two points are held at the tool by
connects (it leaves the gripper along the tool's axis), so its shape follows the tool's angle as well
as the grip's place, lags when the arm moves and swings when it stops. The connects' anchors on the
cable side are set at load time (see neurocb.robot.scene.Cable), since the compiler would compute
them from qpos0. The discrete integrator is the one that integrates flex bending stably.
-->
<mujoco model="ur3_deformable">
  <include file="ur3.xml"/>
  <option timestep="0.003" integrator="discrete" gravity="0 0 -9.81"/>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <material name="floor" rgba="0.55 0.55 0.52 1" specular="0"/>
    <material name="wall" rgba="0.8 0.8 0.78 1" specular="0"/>
    <material name="post" rgba="0.45 0.45 0.45 1" specular="0"/>
    <material name="cable" rgba="0.1 0.3 0.95 1" emission="0.3" specular="0" shininess="0" reflectance="0"/>
  </asset>
  <worldbody>
    <!-- Scenery (floor, wall mount and post) stays in geom group 0, which the camera's measured frames leave out
         (camera.hidden_geom_groups); anything that can colour or hide the target goes in 1-2. -->
    <light name="top" pos="0.6 0.1 2.0" dir="0 0 -1" directional="true" castshadow="false" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="2 2 0.01" material="floor" contype="0" conaffinity="0"/>
    <geom name="mount" type="box" size="0.08 0.01 0.08" pos="0 -0.01 0.4" material="wall" contype="0" conaffinity="0"/>
    <geom name="post" type="cylinder" size="0.012 0.25" pos="0.895 -0.031 0.25" material="post" contype="0" conaffinity="0"/>
    <camera name="overhead" pos="0.70 0.115 1.04" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <flexcomp name="cable" type="grid" dim="1" count="13 1 1" spacing="0.0375 0.0375 0.0375"
              pos="0.6965043 0.07494554 0.51235" axisangle="0 0 1 2.651317" radius="0.006" mass="0.0585"
              material="cable">
      <pin id="0 1"/>
      <edge equality="true"/>
      <elasticity young="1.5e6" poisson="0.49" damping="0.05"/>
      <contact contype="0" conaffinity="0"/>
    </flexcomp>
  </worldbody>
  <equality>
    <connect name="cable_grip" body1="tool" body2="cable_12" anchor="0 0 0.162" solref="0.002 1"/>
    <connect name="cable_clamp" body1="tool" body2="cable_11" anchor="0 0 0.1995" solref="0.002 1"/>
  </equality>
</mujoco>
