<!-- EMU manipulandum. Base frame: origin on the q0 (vertical) axis at the height of the q1 axis.
     q1 drives link 2 (L2 = 0.5 m); q2 drives link 3 (L3 = 0.475 m) through a parallelogram from a
     motor at the base, so q2 is link 3's absolute angle: q2 = emu_q1 + emu_q2rel, modelled by the
     fixed tendon emu_q2 that carries q2's motor, limits and friction. The q1 axis sits L0 = 0.056 m
     from the q0 axis. End effector: centre of the passive spherical wrist.
     Masses, rotor inertia and friction are assumptions documented in docs/models.md. -->
<mujoco>
  <worldbody>
    <body name="emu_base" pos="${emu_base}">
      <geom type="cylinder" size="0.09 0.05" pos="0 0 -0.06" rgba="0.25 0.25 0.3 1" mass="0"/>
      <site name="emu_origin" pos="0 0 0"/>
      <body name="emu_yaw">
        <joint name="emu_q0" type="hinge" axis="0 0 1" range="-45 45"
               armature="0.0213" damping="0.02" frictionloss="0.10"/>
        <!-- Yaw stage carrying the q1 and q2 motors near the axis. Its izz is 0.03 less the
             0.01065 that the emu_rotor2 disc adds about the vertical axis. -->
        <inertial pos="0.02 0 0" mass="6.0" diaginertia="0.04 0.04 0.01935"/>
        <geom type="box" size="0.06 0.08 0.05" rgba="0.3 0.3 0.35 1" mass="0"/>
        <body name="emu_link2" pos="-0.056 0 0">
          <joint name="emu_q1" type="hinge" axis="0 -1 0" range="-15 70"
                 armature="0.0213" damping="0.02" frictionloss="0.10"/>
          <inertial pos="0 0 0.25" mass="0.6" diaginertia="0.0126 0.0126 0.0002"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.5" size="0.015" rgba="0.75 0.75 0.8 1" mass="0"/>
          <body name="emu_link3" pos="0 0 0.5">
            <joint name="emu_q2rel" type="hinge" axis="0 -1 0" damping="0" frictionloss="0"/>
            <inertial pos="-0.20 0 0" mass="0.7" diaginertia="0.0002 0.0125 0.0125"/>
            <geom type="capsule" fromto="0.05 0 0 -0.475 0 0" size="0.013" rgba="0.75 0.75 0.8 1" mass="0"/>
            <!-- Reflected inertia of the q2 rotor, N^2 J_rotor about the q2 axis, carried by the link
                 whose absolute angle is q2. A thin disc, so its mass is negligible. -->
            <body name="emu_rotor2">
              <inertial pos="0 0 0" mass="1e-6" diaginertia="0.01065 0.0213 0.01065"/>
            </body>
            <body name="emu_wrist" pos="-0.475 0 0" quat="0.70710678118654752 0 -0.70710678118654752 0">
              <site name="emu_ee" pos="0 0 0" size="0.012"/>
              <body name="emu_g1">
                <joint name="emu_w1" type="hinge" axis="0 0 1" damping="0.002"/>
                <inertial pos="0 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
                <body name="emu_g2">
                  <joint name="emu_w2" type="hinge" axis="0 1 0" damping="0.002"/>
                  <inertial pos="0 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
                  <body name="emu_splint">
                    <joint name="emu_w3" type="hinge" axis="1 0 0" damping="0.002"/>
                    <inertial pos="0 0 0.04" mass="0.15" diaginertia="2e-4 2e-4 5e-5"/>
                    <geom type="box" size="0.03 0.03 0.06" pos="0 0 0.05" rgba="0.2 0.5 0.8 0.6" mass="0"/>
                    <site name="emu_splint" pos="0 0 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="emu_q2" range="0 1.6580627893946132" frictionloss="0.10" damping="0.02">
      <joint joint="emu_q1" coef="1"/>
      <joint joint="emu_q2rel" coef="1"/>
    </fixed>
  </tendon>
  <actuator>
    <motor name="emu_q0" joint="emu_q0" ctrlrange="-48.5 48.5"/>
    <motor name="emu_q1" joint="emu_q1" ctrlrange="-48.5 48.5"/>
    <motor name="emu_q2" tendon="emu_q2" ctrlrange="-48.5 48.5"/>
  </actuator>
</mujoco>
