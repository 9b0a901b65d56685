from setuptools import find_packages, setup

package_name = 'unicycle_viz'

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
    description='The unicycle robot seen: URDF, tf frames, dead reckoning, markers',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'robot_state = unicycle_viz.robot_state_node:main',
        ],
    },
)
