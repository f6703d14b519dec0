from glob import glob

from setuptools import find_packages, setup

package_name = "lift_hydraulics"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/hook", ["hook/executables_on_path.dsv"]),  # colcon.pkg
        ("share/" + package_name + "/scenarios", glob("lift_hydraulics/scenarios/*.yaml")),
        ("share/" + package_name + "/config", glob("lift_hydraulics/config/*.yaml")),
    ],
    install_requires=["setuptools"],
    package_data={package_name: ["scenarios/*.yaml", "config/*.yaml"]},
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description="Workshop hydraulic lift: design formulas, plant, interlock PLC, scenarios and ROS 2 node",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "lift-scenario = lift_hydraulics.cli_scenario:main",
            "design-report = lift_hydraulics.cli_design:main",
            "lift_node = lift_hydraulics.node:main",
        ],
    },
)
