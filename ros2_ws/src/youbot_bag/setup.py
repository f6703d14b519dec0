from setuptools import find_packages, setup

package_name = "youbot_bag"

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
    description="The graph's bags: the MCAP recorder and the scene it writes, one reader (open_bag), recovery "
                "(youbot-bag-recover) and playback (youbot-bag-play).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "recorder = youbot_bag.recorder:main",
            "youbot-record = youbot_bag.recorder:main",
            "youbot-bag-recover = youbot_bag.recover:main",
            "youbot-bag-play = youbot_bag.bag_play:main",
        ],
    },
)
