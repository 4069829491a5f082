<!-- Options shared by every armrehab scene. Template fields are filled by armrehab::model::render. -->
<mujoco>
  <compiler angle="degree" autolimits="true"/>
  <option timestep="${timestep}" gravity="0 0 -9.81" integrator="Euler">
    <!-- No contacts: the trunk is fixed and robot and arm couple through cuffs (see docs/models.md). -->
    <flag contact="disable"/>
  </option>
</mujoco>
