"""Build script of the `auv_msgs_py` ament_python package (colcon and plain pip)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "auv_msgs_py"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=['numpy', 'pyyaml', 'rosbags'],
    zip_safe=True,
    description="Message contract of the auv-mrafc suite: topic table, QoS profiles, numpy-to-message conversion and NED/FRD to ENU/FLU frames.",
    license="Apache-2.0",
    python_requires=">=3.11",
    entry_points={"console_scripts": [
        "suite_container = auv_msgs_py.ros_runtime.node_container:main",
    ]},
)
