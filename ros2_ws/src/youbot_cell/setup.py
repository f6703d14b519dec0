from glob import glob

from setuptools import find_packages, setup

package_name = "youbot_cell"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/hook", ["hook/executables_on_path.dsv"]),  # colcon.pkg
        # The JSON Schema of a workcell's /task/config (youbot_cell.schema), where tools outside Python find it.
        ("share/" + package_name + "/schemas", glob("youbot_cell/*.schema.json")),
    ],
    package_data={package_name: ["*.schema.json"]},
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="youBot product team",
    maintainer_email="dev@example.com",
    description="The workcell: robot and lift as one cell; the lift zone, the supervisor and its cross-interlocks, "
                "the batch cell and cell_node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "cell_node = youbot_cell.cell_node:main",
            "cell_trajectory_node = youbot_cell.cell_trajectory_node:main",
            "cell_controller_node = youbot_cell.cell_controller_node:main",
            "cell_plant_node = youbot_cell.cell_plant_node:main",
            "cell_lift_node = youbot_cell.cell_lift_node:main",
        ],
    },
)
