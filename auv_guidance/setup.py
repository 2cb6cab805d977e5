"""Build script of the `auv_guidance` ament_python package (colcon and plain pip)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "auv_guidance"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=['numpy', 'scipy', 'auv_msgs_py'],
    zip_safe=True,
    description="Waypoint-spiral and set-point reference generation for the auv-mrafc suite.",
    license="Apache-2.0",
    python_requires=">=3.11",
    entry_points={"console_scripts": [
        "reference_node = auv_guidance.nodes.reference_node:main",
    ]},
)
