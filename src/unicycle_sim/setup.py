from setuptools import find_packages, setup

package_name = 'unicycle_sim'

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
    description='In-process runs of the unicycle robot (no DDS): run, redrive, rerun, sweep',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim = unicycle_sim.run:main_entry',
            'redrive = unicycle_sim.redrive:main',
            'rerun = unicycle_sim.rerun:main',
        ],
    },
)
