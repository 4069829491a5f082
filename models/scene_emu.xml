<mujoco model="emu">
  <include file="common.xml"/>
  <include file="emu.xml"/>
</mujoco>
