<!--
Deformable scene (docs/model.md §9, §10): the wall-mounted UR3 of scene_reach.xml holds one end of a blue
elastic cable (flexcomp, 13 points, 0.24 m rest length) at the tool's grip site; the other end
is pinned to a post. Over the elbow/wrist-1 ranges the grip stays 0.285-0.371 m from the post,
so the cable is always stretched (taut) and lies near the tool's horizontal plane. The camera
straight above sees the cable's centroid. The connect's anchor on the cable side is set at load
time (see neurocb.robot.world), since the compiler would compute it from qpos0.
-->
<mujoco model="ur3_deformable">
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
    <flexcomp name="cable" type="grid" dim="1" count="13 1 1" spacing="0.02 0.02 0.02"
              pos="0.789163 0.025549 0.51235" axisangle="0 0 1 2.651317" radius="0.009" mass="0.1"
              material="cable">
      <pin id="0"/>
      <edge stiffness="1200" damping="2"/>
      <contact contype="0" conaffinity="0"/>
    </flexcomp>
  </worldbody>
  <equality>
    <connect name="cable_grip" body1="tool" body2="cable_12" anchor="0 0 0.162" solref="0.002 1"/>
  </equality>
</mujoco>
