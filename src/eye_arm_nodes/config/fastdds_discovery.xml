<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS discovery timing and user-data transport for the apprentice graph (rmw_fastrtps_cpp),
  loaded through FASTRTPS_DEFAULT_PROFILES_FILE (Fast DDS 2, Jazzy) and
  FASTDDS_DEFAULT_PROFILES_FILE (Fast DDS 3, Kilted), set by scripts/env.sh unless the user
  names a profile of their own.

  Why: a node that restarts (after a crash, or killed) is a new DDS participant that every
  other process must discover before data flows again. With the Fast DDS defaults a participant
  missed by the first announcements is found by the periodic ones, every 3 s, and a killed one
  is forgotten after 20 s. Here a participant announces itself 10 times 50 ms apart when it
  starts, then every 250 ms, and is forgotten 5 s after its last announcement. On localhost
  that is a few small UDP packets a second per process.

  User data goes over UDP, not Fast DDS's shared-memory transport (defaultUnicastLocatorList:
  UDPv4 on every interface, so the same file serves LOCALHOST and SUBNET discovery). Why: a
  process restarted after SIGKILL takes the dead one's participant id and so its shared-memory
  port; it replaces the dead port's segment, while every sender keeps writing into the old one
  until its shared-memory watchdog (a fixed 1 s period, two checks) notices. Measured here: the
  restarted subscriber's first sample came 1.5 to 4 s after the kill with shared memory, 0.3 to
  0.4 s with UDP. A clean exit does not have the problem; a crash does.

  Transports other than that, discovery range (ROS_AUTOMATIC_DISCOVERY_RANGE, ROS_STATIC_PEERS)
  and QoS stay as ROS sets them.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="apprentice_participant" is_default_profile="true">
    <rtps>
      <defaultUnicastLocatorList>
        <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
      </defaultUnicastLocatorList>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>5</sec></leaseDuration>
          <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>50000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
