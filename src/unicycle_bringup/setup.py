from glob import glob

from setuptools import find_packages, setup

package_name = 'unicycle_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # the Foxglove layout (README.md#bags-and-the-replay-tools)
        ('share/' + package_name + '/config', glob('config/*.json')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        # config/ is a symlink to the workspace's config/ (one source of truth)
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/scenarios', glob('config/scenarios/*.yaml')),
        ('share/' + package_name + '/config/dds', glob('config/dds/*.xml')),
        ('share/' + package_name + '/config/campaigns', glob('config/campaigns/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Unicycle developers',
    maintainer_email='dev@unicycle-robot.org',
    description='Launch file, config, the graph runner and its commands of the unicycle robot',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'run = unicycle_bringup.run_cli:main_entry',
        ],
    },
)
