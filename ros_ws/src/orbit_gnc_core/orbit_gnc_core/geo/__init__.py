"""GEO final approach with attitude-coupled relative translation (paper 001). ROS-free."""
