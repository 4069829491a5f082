<mujoco model="able">
  <include file="common.xml"/>
  <include file="able.xml"/>
</mujoco>
