<!-- ABLE exoskeleton, 4 actuated revolute joints: three concurrent shoulder axes and the elbow.
     The exoskeleton shoulder centre sits at the subject's shoulder plus a misalignment offset.
     Link masses, inertias and friction are assumptions documented in docs/models.md. -->
<mujoco>
  <worldbody>
    <body name="able_base" pos="${able_base}">
      <geom type="box" size="0.04 0.04 0.04" pos="0 -0.16 0.10" rgba="0.3 0.3 0.35 1" mass="0"/>
      <site name="able_shoulder" pos="0 0 0"/>
      <body name="able_l1">
        <joint name="able_j1" type="hinge" axis="-1 0 0" range="-10 100"
               armature="0.02" damping="0.05" frictionloss="0.20"/>
        <inertial pos="-0.04 -0.14 0.06" mass="2.0" diaginertia="0.012 0.010 0.008"/>
        <geom type="capsule" fromto="0 -0.16 0.10 0 -0.16 0" size="0.025" rgba="0.4 0.45 0.55 1" mass="0"/>
        <body name="able_l2">
          <joint name="able_j2" type="hinge" axis="0 -1 0" range="-20 90"
                 armature="0.02" damping="0.05" frictionloss="0.20"/>
          <inertial pos="0 -0.13 -0.02" mass="1.5" diaginertia="0.008 0.006 0.006"/>
          <geom type="capsule" fromto="0 -0.16 0 0 -0.10 -0.05" size="0.022" rgba="0.4 0.45 0.55 1" mass="0"/>
          <body name="able_l3">
            <joint name="able_j3" type="hinge" axis="0 0 1" range="-40 70"
                   armature="0.02" damping="0.05" frictionloss="0.15"/>
            <inertial pos="0 -0.07 -${able_com_ua}" mass="1.8" diaginertia="0.016 0.016 0.003"/>
            <geom type="capsule" fromto="0 -0.07 -0.05 0 -0.07 -${able_l_ua}" size="0.02" rgba="0.4 0.45 0.55 1" mass="0"/>
            <site name="able_cuff_ua" pos="0 0 -${cuff_ua_dist}"/>
            <body name="able_l4" pos="0 0 -${able_l_ua}">
              <joint name="able_j4" type="hinge" axis="0 -1 0" range="0 130"
                     armature="0.01" damping="0.03" frictionloss="0.10"/>
              <inertial pos="0.01 -0.05 -${able_com_fa}" mass="1.0" diaginertia="0.008 0.008 0.001"/>
              <geom type="capsule" fromto="0 -0.07 0 0 -0.05 -${able_l_fa}" size="0.018" rgba="0.4 0.45 0.55 1" mass="0"/>
              <site name="able_elbow" pos="0 0 0"/>
              <site name="able_cuff_fa" pos="0 0 -${cuff_fa_dist}"/>
              <site name="able_wrist" pos="0 0 -${able_l_fa}"/>
              <!-- End effector: tip of the hand-held rod, rigid with the forearm (splinted wrist). -->
              <site name="able_ee" pos="${able_ee_pos}" size="0.01"/>
              <geom type="cylinder" fromto="0 0 -${able_l_fa} ${able_ee_pos}" size="0.008" rgba="0.9 0.6 0.1 1" mass="0"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="able_j1" joint="able_j1" ctrlrange="-18 18"/>
    <motor name="able_j2" joint="able_j2" ctrlrange="-18 18"/>
    <motor name="able_j3" joint="able_j3" ctrlrange="-13 13"/>
    <motor name="able_j4" joint="able_j4" ctrlrange="-13 13"/>
  </actuator>
</mujoco>
