<?xml version="1.0" encoding="UTF-8"?>
<!-- A two-edge net written for the dynroute-ksp tests (no internal lanes). -->
<net version="1.9">
    <edge id="E0" from="J0" to="J1" priority="1">
        <lane id="E0_0" index="0" speed="10.00" length="100.00" shape="0,0 100,0"/>
    </edge>
    <edge id="E1" from="J1" to="J2" priority="1">
        <lane id="E1_0" index="0" speed="10.00" length="50.00" shape="100,0 150,0"/>
    </edge>
    <junction id="J0" type="dead_end" x="0.00" y="0.00"/>
    <junction id="J1" type="priority" x="100.00" y="0.00"/>
    <junction id="J2" type="dead_end" x="150.00" y="0.00"/>
    <connection from="E0" to="E1" fromLane="0" toLane="0" dir="s" state="M"/>
</net>
