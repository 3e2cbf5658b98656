<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS (rmw_fastrtps_cpp, Jazzy: Fast DDS 2.14) defaults for the puppeteering graph,
  loaded through FASTRTPS_DEFAULT_PROFILES_FILE (puppet_graph.processes.child_env sets it for
  every process the project starts; export it yourself for `ros2 run`).

  - Discovery: participants announce themselves every 0.5 s (default 3 s) after a faster
    initial burst, so a node whose first announcements were lost in a start-up crowd on a
    loaded machine is matched within a second, not after 3 s.
  - Reliable writers send a heartbeat every 0.1 s (default 3 s): a lost sample is repaired,
    and a last sample acknowledged, within ~0.1 s instead of up to 3 s.
  - A reader holds at most 1000 samples not yet taken (keep-all has no bound otherwise): a
    reader further behind refuses more, its reliable writer keeps them and its history
    fills, and the writer's node is pushed back (ros_io: stages wait, sources slow down) —
    nothing is lost. Unbounded, a stage that fell far behind (tens of thousands of samples
    queued) spent ~3x the CPU per frame taking them: the graph at 1 kHz for 60 s slowed its
    source to ~390 Hz with a 40 s backlog; bounded at 1000 it kept ~670 Hz, 11 s (bench_load).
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
    <data_reader profile_name="puppet_reader" is_default_profile="true">
      <topic>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>100</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_reader>
  </profiles>
</dds>
