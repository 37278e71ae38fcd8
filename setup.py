"""Build and install fc_monitor (ament_python: colcon, or pip in a virtual environment)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'fc_monitor'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + glob('config/*.json')),
    ],
    # The run-time packages from PyPI, unpinned (requirements.txt pins them for `make venv`;
    # on a ROS machine rosdep installs them from package.xml, and colcon's install does not
    # fetch them). The ROS 2 packages (rclpy, the message packages, ament_index_python)
    # come from the ROS installation or its PyPI wheels (requirements.txt), not from here.
    # test/test_package.py compares this list with the code's imports.
    install_requires=['setuptools', 'numpy', 'scipy', 'PyYAML', 'matplotlib', 'Pillow',
                      'mcap', 'mcap-ros2-support', 'zstandard', 'lz4'],
    zip_safe=True,
    maintainer='fc_monitor maintainers',
    maintainer_email='maintainers@fc-monitor.invalid',
    description='Onboard resonance monitor for floating cranes (OMAE2011-49303 model).',
    license='Apache-2.0',
    # `pip install .[hydro]`: Capytaine for `fc-monitor hydro` (the rest never imports it)
    # `pip install .[fleet]`: Dask distributed for `fc-monitor replay --scheduler`
    extras_require={'test': ['pytest'],
                    'hydro': ['capytaine==3.0.0', 'xarray==2026.9.0'],
                    # `pip install .[verify]`: MuJoCo for `fc-monitor verify`
                    'verify': ['mujoco==4.0.0'],
                    'fleet': ['distributed==2026.11.0', 'dask==2026.11.0'],
                    # `pip install .[view]`: the operator's view (view_port, fc-monitor view)
                    'view': ['foxglove-sdk==0.30.3'],
                    # `pip install .[spectra]`: SWAN and WAVEWATCH III spectral forecasts for
                    # fc-monitor window (wavespectra; netCDF4 for WAVEWATCH III's netCDF-4),
                    # unpinned: requirements.txt pins them
                    'spectra': ['wavespectra', 'netCDF4']},
    entry_points={
        'console_scripts': [
            'fc-monitor = fc_monitor.cli.main:main',
            'monitor = fc_monitor.ros.node:main',
        ],
    },
)
