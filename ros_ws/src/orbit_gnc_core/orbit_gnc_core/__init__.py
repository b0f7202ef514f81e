"""orbit_gnc_core: the ROS-free guidance, navigation and control core of orbit_gnc.

Everything here is plain numpy/scipy/osqp code, SI units (m, kg, s, rad)
throughout. Nothing in this package imports rclpy; the ROS 2 nodes in the
``orbit_gnc`` package are thin adapters around these objects.
"""

__version__ = '0.1.0'
