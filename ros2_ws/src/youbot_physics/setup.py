from setuptools import find_packages, setup

package_name = "youbot_physics"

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
    description="The physics check: a recorded run replayed in MuJoCo (grasp, carry, place, collisions).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "youbot-physics = youbot_physics.cli:main",
        ],
        # youbot-analyze (below this package: the check reads bags through it) runs the check through this.
        "youbot_physics.checks": [
            "signals = youbot_physics.hooks:check_signals",
        ],
    },
)
