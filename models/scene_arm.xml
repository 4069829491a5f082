<mujoco model="arm">
  <include file="common.xml"/>
  <include file="arm.xml"/>
</mujoco>
