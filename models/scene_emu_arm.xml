<mujoco model="emu_arm">
  <include file="common.xml"/>
  <include file="emu.xml"/>
  <include file="arm.xml"/>
</mujoco>
