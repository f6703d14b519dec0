from setuptools import find_packages, setup

package_name = "youbot_control"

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
    description="Controller node: feedforward + PI task-space control through youbot_core.servo (the compiled control step).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "controller_node = youbot_control.controller_node:main",
        ],
    },
)
