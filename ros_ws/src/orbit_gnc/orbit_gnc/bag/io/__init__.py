"""Bag file I/O without ROS on the hot path: rosbag2-layout MCAP writing and reading.

Modules (one job each):

- ``mcap_bag_writer``: :class:`BagWriter`, folder + ``NAME_k.mcap`` split files;
  ``direct_stream``: the unbuffered file it writes through.
- ``msg_definition`` / ``type_hash`` / ``interface_files``: schema text and
  RIHS01 hashes from the installed ``share/<pkg>/msg`` files (as rosbag2 and
  rosidl produce them; where rosbags' own generators differ is documented there).
- ``qos_yaml``: offered QoS in rosbag2's v9 YAML; ``metadata_yaml``: metadata.yaml;
  ``topic_record``: what is stored per topic; ``yaml_dump``: the YAML emitter.
- ``mcap_file_reader`` / ``bag_files`` / ``bag_reader``: validated reading
  (one-line :class:`errors.BagError` on bad input), partial reads of killed files.
- ``decode``: CDR bytes to message objects (rosbags' Jazzy typestore).
- ``bag_scenario``: the scenario stored in a bag, loaded with the core's loader.
- ``integrity``: every MCAP CRC (chunk, data section, summary) and a record walk
  that steps over a damaged chunk and names it.
- ``recovery``: rebuild summary and metadata.yaml after SIGKILL or corruption,
  keeping every intact chunk.
- ``verify``: ``orbit-gnc bag verify``: CRCs plus per-step stamps against the plant's grid.
"""
