from setuptools import find_packages, setup

package_name = 'orbit_gnc'

# Node executables: `ros2 run orbit_gnc <name>` after colcon build, and console
# scripts on the venv PATH after pip install.
NODES = [
    'orbit_sim_node = orbit_gnc.nodes.orbit_sim_node:main',
    'orbit_mpc_node = orbit_gnc.nodes.orbit_mpc_node:main',
    'attitude_pd_node = orbit_gnc.nodes.attitude_pd_node:main',
    'mcap_recorder_node = orbit_gnc.nodes.mcap_recorder_node:main',
    'foxglove_bridge_node = orbit_gnc.nodes.foxglove_bridge_node:main',
]

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={'orbit_gnc': ['graph/fastdds_profile.xml', 'foxglove/*.json']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    # Every third-party module the package imports, by distribution name (the core's
    # test/test_dependencies.py checks the list against the imports); package.xml holds the same
    # as rosdep keys. std_msgs is never imported: its Header definition is read from share/
    # when a bag's schemas are written (bag/io/msg_definition.py).
    install_requires=['setuptools', 'orbit_gnc_core', 'rclpy', 'builtin_interfaces', 'diagnostic_msgs',
                      'geometry_msgs', 'nav_msgs', 'rcl_interfaces', 'rosgraph_msgs', 'std_msgs',
                      'numpy', 'pyyaml', 'matplotlib', 'tqdm', 'mcap', 'rosbags',
                      'foxglove-sdk', 'plotly'],
    zip_safe=True,
    maintainer='orbit_gnc developers',
    maintainer_email='dev@orbit-gnc.invalid',
    description='ROS 2 node graph and command line of orbit_gnc.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': NODES + ['orbit-gnc = orbit_gnc.cli.main:main'],
    },
)
