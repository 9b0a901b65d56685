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
        # the Foxglove layout (README, Replay and analysis)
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
    description='Recorder, graph runner and launch files of the unicycle robot',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            # bag replay for analysis
            'redrive = unicycle_bringup.redrive:main',
            'rerun = unicycle_bringup.rerun:main',
            'replay = unicycle_bringup.replay:main',
            'recorder = unicycle_bringup.recorder_node:main',
            'bag_recover = unicycle_bringup.bag_writer:recover_main',
            'run = unicycle_bringup.run_cli:main_entry',
            'bench = unicycle_bringup.bench:main',
            'friction_table = unicycle_bringup.friction_eval:main',
            'friction_figures = unicycle_bringup.friction_figures:main',
            'friction_train = unicycle_bringup.friction_train:main_entry',
            'campaign = unicycle_bringup.campaign_cli:main_entry',
        ],
    },
)
