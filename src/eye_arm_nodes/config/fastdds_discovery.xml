<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS discovery timing for the apprentice graph (rmw_fastrtps_cpp), loaded through
  FASTRTPS_DEFAULT_PROFILES_FILE (Fast DDS 2, Jazzy) and FASTDDS_DEFAULT_PROFILES_FILE (Fast DDS
  3, Kilted), set by scripts/env.sh unless the user names a profile of their own.

  Why: a node that restarts (after a crash, or killed) is a new DDS participant that every
  other process must discover before data flows again. With the Fast DDS defaults a participant
  missed by the first announcements is found by the periodic ones, every 3 s, and a killed one
  is forgotten after 20 s. Here a participant announces itself 10 times 50 ms apart when it
  starts, then every 250 ms, and is forgotten 5 s after its last announcement. On localhost
  that is a few small UDP packets a second per process.

  It changes timing only: transports, discovery range (ROS_AUTOMATIC_DISCOVERY_RANGE,
  ROS_STATIC_PEERS) and QoS stay as ROS sets them.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="apprentice_participant" is_default_profile="true">
    <rtps>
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
