<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the unicycle graph: every socket on loopback, discovery on this host.

  The graph runner (make run, tools/run.sh) and the launch file give it to every node as
  FASTRTPS_DEFAULT_PROFILES_FILE, with ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT: this
  profile's transports are the only ones.  Without it Fast DDS binds its UDP sockets to
  0.0.0.0 (every interface) even when discovery is limited to localhost.  UDP on
  127.0.0.1 only (interfaceWhiteList) carries discovery and data.  No shared memory:
  rmw_fastrtps's LOCALHOST range adds a shared-memory transport to any profile, and
  through it a realtime time source's step thread waited 0.2-1 s on the inter-process
  mutex of a tool's port (ros2 topic echo) whose process was descheduled holding it
  (docs/performance.md#realtime-with-tools-joining).  Tools in the LOCALHOST range find the graph by
  unicast on 127.0.0.1 as before.

  Going off-host (nodes on several machines): run with UNICYCLE_DDS_PROFILE=none
  (runner) or dds_profile:='' (launch) and ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET, or point
  UNICYCLE_DDS_PROFILE / dds_profile:= at a profile of your own.  docs/design.md#dds-and-domains.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>unicycle_loopback_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
      <!-- discovery by unicast to the well-known ports of participants 0-31 on
           127.0.0.1 (as rmw_fastrtps's LOCALHOST range): the graph and its tools -->
      <maxInitialPeersRange>32</maxInitialPeersRange>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="unicycle_localhost" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>unicycle_loopback_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <!-- start-up: a participant created after another's initial announcements
           had ended was found only at that one's next periodic announcement (3 s); 30 x
           100 ms covers the whole start of the graph (the last node is constructed within
           about 3 s on a slow 2-core machine) -->
      <builtin>
        <discovery_config>
          <!-- liveness: a participant killed with SIGKILL leaves the others' graph view
               when its lease ends: 1.5 s here (announced every 0.25 s; Fast DDS's default
               20 s kept a dead node in the graph that long) -->
          <leaseDuration>
            <sec>1</sec>
            <nanosec>500000000</nanosec>
          </leaseDuration>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>250000000</nanosec>
          </leaseAnnouncement>
          <initialAnnouncements>
            <count>30</count>
            <period>
              <sec>0</sec>
              <nanosec>100000000</nanosec>
            </period>
          </initialAnnouncements>
        </discovery_config>
        <!-- no multicast: discovery by unicast on 127.0.0.1 only (a multicast socket
             listens on 239.255.0.1, on every interface that joined the group) -->
        <metatrafficUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
  <!-- end of a run: the time source waits until its last samples are acknowledged
       before it exits; a reliable reader acknowledges when a heartbeat asks, and Fast
       DDS's default heartbeat period (3 s) kept the plant 2 s past the end of a realtime
       run; at 100 ms it exits within about 0.1 s (a heartbeat is a few dozen bytes) -->
  <data_writer profile_name="unicycle_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>100000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
