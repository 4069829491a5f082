<mujoco model="able_arm">
  <include file="common.xml"/>
  <include file="able.xml"/>
  <include file="arm.xml"/>
</mujoco>
