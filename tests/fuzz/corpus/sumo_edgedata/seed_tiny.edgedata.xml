<?xml version="1.0" encoding="UTF-8"?>
<!-- Four 30 s intervals on tiny.net.xml: E0 entered in each, E1 once with a standing vehicle. -->
<meandata>
    <interval begin="0.00" end="30.00" id="tt">
        <edge id="E0" sampledSeconds="12.00" traveltime="11.00" speed="9.00" entered="1" left="1"/>
        <edge id="E1" sampledSeconds="0.00" entered="0" left="0"/>
    </interval>
    <interval begin="30.00" end="60.00" id="tt">
        <edge id="E0" sampledSeconds="15.00" traveltime="14.00" speed="7.10" entered="1" left="1"/>
    </interval>
    <interval begin="60.00" end="90.00" id="tt">
        <edge id="E0" sampledSeconds="11.00" traveltime="10.50" speed="9.50" entered="1" left="1"/>
        <edge id="E1" sampledSeconds="30.00" traveltime="400.00" speed="0.50" entered="0" left="0"/>
    </interval>
    <interval begin="90.00" end="120.00" id="tt">
        <edge id="E0" sampledSeconds="12.00" traveltime="12.00" speed="8.30" entered="1" left="1"/>
    </interval>
</meandata>
