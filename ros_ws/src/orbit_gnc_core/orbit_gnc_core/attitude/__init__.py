"""Attitude kinematics, dynamics and control (GEO paper 001, eq 6-19, 28-29). ROS-free."""
