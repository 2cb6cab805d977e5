<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the suite's processes (scripts/launch_suite.sh, docker/compose.yaml and
  bench/bench_lockstep.py set FASTRTPS_DEFAULT_PROFILES_FILE to it):
  - more initial discovery announcements (10 x 100 ms): a participant that misses the first one
    otherwise waits for the next periodic announcement, and the lockstep start-up gates with it
    (measured: peers matched ~2 s sooner per run);
  - a 4 MiB shared-memory segment and a 4096-message port queue instead of 0.5 MiB / 512: the
    recorder takes ~17 messages per step, and a briefly descheduled reader otherwise overflows the
    queue (a lost sample then waits for the writer's resend).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>auv_shm</transport_id>
        <type>SHM</type>
        <segment_size>4194304</segment_size>
        <port_queue_capacity>4096</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>auv_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="auv_mrafc_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>auv_shm</transport_id>
          <transport_id>auv_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
