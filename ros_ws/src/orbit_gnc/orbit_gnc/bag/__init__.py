"""Bag tools without ROS on the hot path: rosbag2-layout MCAP writing and reading.

Modules (one job each):

- ``mcap_bag_writer``: :class:`BagWriter`, folder + ``NAME_k.mcap`` split files.
- ``msg_definition`` / ``type_hash`` / ``interface_files``: schema text and
  RIHS01 hashes from the installed ``share/<pkg>/msg`` files.
- ``qos_yaml``: offered QoS in rosbag2's v9 YAML; ``metadata_yaml``: metadata.yaml.
- ``mcap_file_reader`` / ``bag_files`` / ``bag_reader``: validated reading
  (one-line :class:`errors.BagError` on bad input), partial reads of killed files.
- ``integrity``: every MCAP CRC (chunk, data section, summary) and a record walk
  that steps over a damaged chunk and names it.
- ``recovery``: rebuild summary and metadata.yaml after SIGKILL or corruption,
  keeping every intact chunk.
- ``verify``: ``orbit-gnc bag verify``: CRCs plus per-step stamps against the plant's grid.
- ``decode``, ``series``, ``bag_scenario``, ``bag_metrics``, ``bag_info``,
  ``bag_plot``, ``bag_export``, ``bag_compare``: analysis for ``orbit-gnc bag``.
- ``player``: ``orbit-gnc bag play`` (the only module here that uses rclpy).
"""
