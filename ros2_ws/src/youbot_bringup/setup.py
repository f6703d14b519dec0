from glob import glob

from setuptools import find_packages, setup

package_name = "youbot_bringup"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/hook", ["hook/executables_on_path.dsv"]),  # colcon.pkg
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description="Graph description, launcher (youbot-launch), the ros2 launch file and youbot-replay of the youBot pick-and-place graph.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "youbot-launch = youbot_bringup.launcher:main",
            "youbot-replay = youbot_bringup.replay:main",
        ],
    },
)
