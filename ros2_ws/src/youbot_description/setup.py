from glob import glob

from setuptools import find_packages, setup

package_name = "youbot_description"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/urdf", glob("youbot_description/urdf/*.urdf")),
        ("share/" + package_name + "/foxglove", glob("youbot_description/foxglove/*.json")),
    ],
    install_requires=["setuptools"],
    package_data={package_name: ["urdf/*.urdf", "foxglove/*.json"]},
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description="URDFs of the youBot and the hydraulic lift, their kinematics, and the Foxglove layout",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [],
    },
)
