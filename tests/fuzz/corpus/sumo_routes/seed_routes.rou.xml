<?xml version="1.0" encoding="UTF-8"?>
<!-- Two cars on tiny.net.xml: one routed, one a trip. -->
<routes>
    <vehicle id="a" depart="0"><route edges="E0 E1"/></vehicle>
    <trip id="b" depart="2" from="E0" to="E1"/>
</routes>
