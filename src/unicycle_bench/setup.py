from setuptools import find_packages, setup

package_name = 'unicycle_bench'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Unicycle developers',
    maintainer_email='dev@unicycle-robot.org',
    description='Benchmarks of the unicycle robot (make bench); nothing imports it',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'bench = unicycle_bench.bench:main',
            'null_plant = unicycle_bench.null_nodes:plant_main',
            'null_longitudinal_controller = unicycle_bench.null_nodes:longitudinal_main',
            'null_lateral_controller = unicycle_bench.null_nodes:lateral_main',
            'null_friction_compensator = unicycle_bench.null_nodes:compensator_main',
        ],
    },
)
