<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS (rmw_fastrtps_cpp, Jazzy: Fast DDS 2.14) defaults for the puppeteering graph,
  loaded through FASTRTPS_DEFAULT_PROFILES_FILE (mocap_bridge.graph.child_env sets it for
  every process the project starts; export it yourself for `ros2 run`).

  - Discovery: participants announce themselves every 0.5 s (default 3 s) after a faster
    initial burst, so a node whose first announcements were lost in a start-up crowd on a
    loaded machine is matched within a second, not after 3 s.
  - Reliable writers send a heartbeat every 0.1 s (default 3 s): a lost sample is repaired,
    and a last sample acknowledged, within ~0.1 s instead of up to 3 s.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="puppet_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="puppet_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
