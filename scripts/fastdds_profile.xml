<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the suite's processes (scripts/launch_suite.sh, docker/compose.yaml and
  bench/bench_lockstep.py set FASTRTPS_DEFAULT_PROFILES_FILE to it):
  - more initial discovery announcements (10 x 100 ms): a participant that misses the first one
    otherwise waits for the next periodic announcement, and the lockstep start-up gates with it
    (measured: peers matched ~2 s sooner per run);
  - a 4 MiB shared-memory segment and a 4096-message port queue instead of 0.5 MiB / 512: the
    recorder takes ~17 messages per step, and a briefly descheduled reader otherwise overflows the
    queue (a lost sample then waits for the writer's resend);
  - writers (every reliable one: the lockstep streams) with a 50 ms NACK suppression and a 100 ms
    heartbeat period instead of 0 and 3 s: with 0, every sample sent to a reliable reader in another
    process re-arms the reader's NACK-suppression timer, which wakes the participant's event thread
    (dds.ev) at once, so each write costs a thread wake-up per reader and usually preempts the
    writing thread (measured on the paper_ideal/MRAFC graph: ~48 -> ~24 voluntary and ~28 -> ~7
    involuntary context switches per lockstep step over the six processes; controller event thread
    13.7 -> 1.3 wake-ups per step). A NACK for a sample sent less than 50 ms ago is ignored, so a
    sample lost on shared memory is resent after the next heartbeat (<= 100 ms later) instead of
    at once, and acknowledged samples leave the keep-all writer histories within 100 ms.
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
    <data_writer profile_name="auv_mrafc_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackSupressionDuration><sec>0</sec><nanosec>50000000</nanosec></nackSupressionDuration>
      </times>
    </data_writer>
  </profiles>
</dds>
