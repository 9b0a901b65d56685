from setuptools import find_packages, setup

package_name = 'unicycle_bag'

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
    description='Recorder, bag writer and reader, recovery and replay of the unicycle robot',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = unicycle_bag.recorder_node:main',
            'replay = unicycle_bag.replay:main',
            'bag_recover = unicycle_bag.recover:recover_main',
            'viewer = unicycle_bag.viewer_node:main',
        ],
    },
)
