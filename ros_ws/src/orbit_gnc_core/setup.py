from glob import glob

from setuptools import find_packages, setup

package_name = 'orbit_gnc_core'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['config/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('orbit_gnc_core/config/*.yaml')),
    ],
    # Every third-party module the package imports, by distribution name (test/test_dependencies.py
    # checks the list against the imports); package.xml holds the same as rosdep keys.
    # dask + distributed: only the PSO backend 'dask' (pso/backends.py) imports them.
    install_requires=['setuptools', 'numpy', 'scipy', 'osqp', 'highspy', 'pyyaml', 'numba', 'llvmlite', 'matplotlib', 'tqdm',
                      'dask', 'distributed'],
    zip_safe=True,
    maintainer='orbit_gnc developers',
    maintainer_email='dev@orbit-gnc.invalid',
    description='ROS-free GNC core of orbit_gnc.',
    license='Apache-2.0',
    tests_require=['pytest'],
)
