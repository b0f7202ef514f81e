"""Shared ROS 2 helpers of the orbit_gnc nodes (message conversion, parameters,
diagnostics, QoS, lockstep bookkeeping, spinning). Only these modules and the
nodes import rclpy; the core stays ROS-free."""
