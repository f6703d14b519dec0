from glob import glob

from setuptools import find_packages, setup

package_name = "youbot_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        # The JSON Schemas of the topics that carry JSON (youbot_ros.schemas), where tools outside Python find them.
        ("share/" + package_name + "/schemas", glob("youbot_ros/schemas/*.schema.json")),
    ],
    package_data={package_name: ["schemas/*.schema.json"]},
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description=(
        "ROS glue shared by the youBot nodes: QoS profiles, topic names, message <-> array conversions, "
        "declared parameters and the node entry-point wrapper."
    ),
    license="Apache-2.0",
    entry_points={
        "console_scripts": [],
    },
)
