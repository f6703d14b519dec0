from glob import glob

from setuptools import find_packages, setup

package_name = "youbot_core"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/hook", ["hook/executables_on_path.dsv"]),  # colcon.pkg
        ("share/" + package_name + "/config", glob("youbot_core/config/*.yaml")),
    ],
    install_requires=["setuptools"],
    package_data={package_name: ["config/*.yaml"]},
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description="Pure-Python youBot mobile manipulation core: SE(3), kinematics, trajectory, control, plant",
    license="Apache-2.0",
)
