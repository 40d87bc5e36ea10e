<net version="1.9">
  <edge id=":J1_0" function="internal"><lane id=":J1_0_0" index="0" speed="5" length="6"/></edge>
  <edge id="E0" from="J0" to="J1"><lane id="E0_0" index="0" speed="13.9" length="100"/></edge>
  <edge id="E1" from="J1" to="J2"><lane id="E1_0" index="0" speed="8" length="50"/>
    <lane id="E1_1" index="1" speed="8" length="50" allow="bus"/></edge>
  <edge id="E2" from="J2" to="J0"><lane id="E2_0" index="0" speed="10" length="80"/></edge>
  <tlLogic id="J1" type="static" programID="0" offset="7">
    <phase duration="30" state="Gr"/><phase duration="3" state="yr"/><phase duration="20" state="rG"/>
  </tlLogic>
  <junction id="J0" type="priority" x="0" y="0"/>
  <junction id="J1" type="traffic_light" x="100" y="0"/>
  <junction id="J2" type="priority" x="150" y="0"/>
  <connection from="E0" to="E1" fromLane="0" toLane="0" via=":J1_0_0" tl="J1" linkIndex="0" dir="s" state="O"/>
  <connection from="E1" to="E2" fromLane="0" toLane="0" dir="r" state="M"/>
  <connection from="E2" to="E0" fromLane="0" toLane="0" dir="r" state="M"/>
  <connection from=":J1_0" to="E1" fromLane="0" toLane="0" dir="s" state="M"/>
</net>
