from setuptools import find_packages, setup

package_name = "youbot_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/hook", ["hook/executables_on_path.dsv"]),  # colcon.pkg
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description="Kinematic plant simulator node: arm, wheels, gripper and cube; owns simulated time.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "plant_node = youbot_sim.plant_node:main",
        ],
    },
)
