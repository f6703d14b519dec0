from setuptools import find_packages, setup

package_name = "youbot_cell"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description="The workcell: robot and lift as one cell, the lift zone and the cross-interlocks (pure logic).",
    license="Apache-2.0",
)
