<?xml version="1.0" encoding="UTF-8" ?>
<!-- orbit_gnc's Fast DDS participant profile, set by `orbit-gnc launch` (FASTRTPS_DEFAULT_PROFILES_FILE)
     unless the user names one. Why: with Fast DDS's default 20 s participant lease, a SIGKILLed node
     stays matched for 20 s; its KEEP_ALL readers hold the writers' histories, so a lockstep plant
     stalled for 20 s after a recorder died (measured, bench/fault_matrix.py). 5 s, announced every
     1 s: a dead node is dropped within ~5 s, and a node paused (SIGSTOP) for less than ~4 s keeps
     its matches. See docs/ros_interfaces.md, "Bringup and supervision". -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="orbit_gnc_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
          <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
