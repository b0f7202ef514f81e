"""Process-level graph tools: free ROS_DOMAIN_ID, discovery defaults, launcher."""
