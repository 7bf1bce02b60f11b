<mujoco model="jaco2_3f">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.004" integrator="implicitfast" impratio="5"/>
  <size memory="4M"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <default>
    <geom margin="0.001"/>
    <default class="jaco2_3f">
      <joint type="hinge" damping="0.2" armature="0.01"/>
      <geom condim="3" friction="1 0.005 0.0001" rgba="0.25 0.25 0.28 1"/>
      <site size="0.002" rgba="0.9 0.1 0.1 1" group="4"/>
      <default class="rangefinder">
        <site size="0.003" rgba="1 0 0 1" group="3"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="hand" pos="0 0 0.3" childclass="jaco2_3f" gravcomp="1">
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
      <joint name="hand_slide_x" type="slide" axis="1 0 0" range="-0.5 0.5" damping="0" armature="0"/>
      <joint name="hand_slide_y" type="slide" axis="0 1 0" range="-0.5 0.5" damping="0" armature="0"/>
      <joint name="hand_slide_z" type="slide" axis="0 0 1" range="0 0.5" damping="0" armature="0"/>
      <body name="palm" quat="1 0 0 0" gravcomp="1">
        <geom name="palm" type="box" size="0.0525 0.0465 0.0605" pos="0 -0.0465 0" mass="0.5"/>
        <site name="palm_frame" pos="0 0 0"/>
        <site name="range_palm_centre" class="rangefinder" pos="0 0.0005 0" zaxis="0 1 0"/>
        <site name="range_palm_x_pos" class="rangefinder" pos="0.015 0.0005 0" zaxis="0 1 0"/>
        <site name="range_palm_x_neg" class="rangefinder" pos="-0.015 0.0005 0" zaxis="0 1 0"/>
        <site name="range_palm_z_pos" class="rangefinder" pos="0 0.0005 0.02" zaxis="0 1 0"/>
        <site name="range_palm_z_neg" class="rangefinder" pos="0 0.0005 -0.02" zaxis="0 1 0"/>
        <body name="f1_proximal" pos="-0.03126 0.004669999999999994 0.00279" quat="0.09989151778094153 -0.31718255645929294 -0.9424896677655321 0.033617505984000574" gravcomp="1">
          <joint name="f1_proximal" axis="0 0 1" range="0 2"/>
          <geom name="f1_proximal" type="capsule" fromto="0 0 0 0.044 0 0" size="0.009" mass="0.01"/>
          <site name="f1_proximal_centre" pos="0.022 0 0"/>
          <site name="f1_proximal_tip" pos="0.053 0 0"/>
          <site name="range_proximal_f1_20mm" class="rangefinder" pos="0.02 0.0095 0" zaxis="0 1 0"/>
          <site name="range_proximal_f1_30mm" class="rangefinder" pos="0.03 0.0095 0" zaxis="0 1 0"/>
          <body name="f1_distal" pos="0.044 -0.003 0" gravcomp="1">
            <joint name="f1_distal" axis="0 0 1" range="0 2"/>
            <geom name="f1_distal" type="capsule" fromto="0 0 0 0.045 0 0" size="0.008" mass="0.01"/>
            <site name="f1_distal_centre" pos="0.0225 0 0"/>
            <site name="f1_distal_tip" pos="0.053 0 0"/>
            <site name="range_distal_f1_20mm" class="rangefinder" pos="0.02 0.0085 0" zaxis="0 1 0"/>
            <site name="range_distal_f1_30mm" class="rangefinder" pos="0.03 0.0085 0" zaxis="0 1 0"/>
          </body>
        </body>
        <body name="f2_proximal" pos="0.02707 0.004820000000000005 -0.02226" quat="0.9437317126742123 0.029407506627114697 0.08738151969182095 0.31760057157272603" gravcomp="1">
          <joint name="f2_proximal" axis="0 0 1" range="0 2"/>
          <geom name="f2_proximal" type="capsule" fromto="0 0 0 0.044 0 0" size="0.009" mass="0.01"/>
          <site name="f2_proximal_centre" pos="0.022 0 0"/>
          <site name="f2_proximal_tip" pos="0.053 0 0"/>
          <site name="range_proximal_f2_20mm" class="rangefinder" pos="0.02 0.0095 0" zaxis="0 1 0"/>
          <site name="range_proximal_f2_30mm" class="rangefinder" pos="0.03 0.0095 0" zaxis="0 1 0"/>
          <body name="f2_distal" pos="0.044 -0.003 0" gravcomp="1">
            <joint name="f2_distal" axis="0 0 1" range="0 2"/>
            <geom name="f2_distal" type="capsule" fromto="0 0 0 0.045 0 0" size="0.008" mass="0.01"/>
            <site name="f2_distal_centre" pos="0.0225 0 0"/>
            <site name="f2_distal_tip" pos="0.053 0 0"/>
            <site name="range_distal_f2_20mm" class="rangefinder" pos="0.02 0.0085 0" zaxis="0 1 0"/>
            <site name="range_distal_f2_30mm" class="rangefinder" pos="0.03 0.0085 0" zaxis="0 1 0"/>
          </body>
        </body>
        <body name="f3_proximal" pos="0.02707 0.004820000000000005 0.02226" quat="0.9437317126742123 -0.029407506627114638 -0.08738151969182098 0.31760057157272603" gravcomp="1">
          <joint name="f3_proximal" axis="0 0 1" range="0 2"/>
          <geom name="f3_proximal" type="capsule" fromto="0 0 0 0.044 0 0" size="0.009" mass="0.01"/>
          <site name="f3_proximal_centre" pos="0.022 0 0"/>
          <site name="f3_proximal_tip" pos="0.053 0 0"/>
          <site name="range_proximal_f3_20mm" class="rangefinder" pos="0.02 0.0095 0" zaxis="0 1 0"/>
          <site name="range_proximal_f3_30mm" class="rangefinder" pos="0.03 0.0095 0" zaxis="0 1 0"/>
          <body name="f3_distal" pos="0.044 -0.003 0" gravcomp="1">
            <joint name="f3_distal" axis="0 0 1" range="0 2"/>
            <geom name="f3_distal" type="capsule" fromto="0 0 0 0.045 0 0" size="0.008" mass="0.01"/>
            <site name="f3_distal_centre" pos="0.0225 0 0"/>
            <site name="f3_distal_tip" pos="0.053 0 0"/>
            <site name="range_distal_f3_20mm" class="rangefinder" pos="0.02 0.0085 0" zaxis="0 1 0"/>
            <site name="range_distal_f3_30mm" class="rangefinder" pos="0.03 0.0085 0" zaxis="0 1 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="palm" body2="f1_distal"/>
    <exclude body1="palm" body2="f2_distal"/>
    <exclude body1="palm" body2="f3_distal"/>
    <exclude body1="f1_proximal" body2="f2_proximal"/>
    <exclude body1="f1_proximal" body2="f3_proximal"/>
    <exclude body1="f1_distal" body2="f2_proximal"/>
    <exclude body1="f1_distal" body2="f3_proximal"/>
    <exclude body1="f2_proximal" body2="f3_proximal"/>
    <exclude body1="f2_proximal" body2="f3_distal"/>
    <exclude body1="f2_distal" body2="f3_proximal"/>
    <exclude body1="f2_distal" body2="f3_distal"/>
  </contact>
  <tendon>
    <fixed name="f1_coupling">
      <joint joint="f1_distal" coef="1"/>
      <joint joint="f1_proximal" coef="-0.5"/>
    </fixed>
    <fixed name="f2_coupling">
      <joint joint="f2_distal" coef="1"/>
      <joint joint="f2_proximal" coef="-0.5"/>
    </fixed>
    <fixed name="f3_coupling">
      <joint joint="f3_distal" coef="1"/>
      <joint joint="f3_proximal" coef="-0.5"/>
    </fixed>
  </tendon>
  <equality>
    <tendon name="f1_coupling" tendon1="f1_coupling" solref="0.005 1"/>
    <tendon name="f2_coupling" tendon1="f2_coupling" solref="0.005 1"/>
    <tendon name="f3_coupling" tendon1="f3_coupling" solref="0.005 1"/>
  </equality>
  <actuator>
    <velocity name="hand_slide_x" joint="hand_slide_x" kv="150" ctrlrange="-0.5 0.5"/>
    <velocity name="hand_slide_y" joint="hand_slide_y" kv="150" ctrlrange="-0.5 0.5"/>
    <velocity name="hand_slide_z" joint="hand_slide_z" kv="150" ctrlrange="-0.5 0.5"/>
    <velocity name="f1" joint="f1_proximal" kv="2.5" ctrlrange="-0.8 0.8"/>
    <velocity name="f2" joint="f2_proximal" kv="2.5" ctrlrange="-0.8 0.8"/>
    <velocity name="f3" joint="f3_proximal" kv="2.5" ctrlrange="-0.8 0.8"/>
  </actuator>
  <sensor>
    <rangefinder name="range_palm_centre" site="range_palm_centre"/>
    <rangefinder name="range_palm_x_pos" site="range_palm_x_pos"/>
    <rangefinder name="range_palm_x_neg" site="range_palm_x_neg"/>
    <rangefinder name="range_palm_z_pos" site="range_palm_z_pos"/>
    <rangefinder name="range_palm_z_neg" site="range_palm_z_neg"/>
    <rangefinder name="range_proximal_f1_20mm" site="range_proximal_f1_20mm"/>
    <rangefinder name="range_proximal_f1_30mm" site="range_proximal_f1_30mm"/>
    <rangefinder name="range_proximal_f2_20mm" site="range_proximal_f2_20mm"/>
    <rangefinder name="range_proximal_f2_30mm" site="range_proximal_f2_30mm"/>
    <rangefinder name="range_proximal_f3_20mm" site="range_proximal_f3_20mm"/>
    <rangefinder name="range_proximal_f3_30mm" site="range_proximal_f3_30mm"/>
    <rangefinder name="range_distal_f1_20mm" site="range_distal_f1_20mm"/>
    <rangefinder name="range_distal_f1_30mm" site="range_distal_f1_30mm"/>
    <rangefinder name="range_distal_f2_20mm" site="range_distal_f2_20mm"/>
    <rangefinder name="range_distal_f2_30mm" site="range_distal_f2_30mm"/>
    <rangefinder name="range_distal_f3_20mm" site="range_distal_f3_20mm"/>
    <rangefinder name="range_distal_f3_30mm" site="range_distal_f3_30mm"/>
  </sensor>
</mujoco>
