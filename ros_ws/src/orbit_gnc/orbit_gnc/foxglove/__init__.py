"""Live view of a run or a bag in Foxglove (``orbit-gnc launch --foxglove``, ``bag play --foxglove``).

- :mod:`orbit_gnc.foxglove.server`: :class:`~orbit_gnc.foxglove.server.LiveView`, the
  WebSocket server (``foxglove-sdk``) with one ROS 2 channel per topic and the scene;
- :mod:`orbit_gnc.foxglove.scene`: frames, Earth, reference orbit, trails, thrust, body axes;
- :mod:`orbit_gnc.foxglove.layout`: the shipped layout files (``layout*.json`` here);
- :mod:`orbit_gnc.foxglove.client`: a minimal protocol client (the tests' viewer).

The graph side is ``orbit_gnc.nodes.foxglove_bridge_node``; how to connect the app:
``docs/foxglove.md``.
"""
