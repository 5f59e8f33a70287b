from setuptools import setup

package_name = "intent_disambiguation_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/launch", ["launch/shared_control.launch.py"]),
        ("share/" + package_name + "/config", ["config/shared_control.yaml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Intent disambiguation contributors",
    maintainer_email="maintainers@example.invalid",
    description="Shared-control node over the intent_disambiguation package",
    license="MIT OR Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "shared_control = intent_disambiguation_ros.node:main",
        ],
    },
)
