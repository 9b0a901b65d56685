from setuptools import find_packages, setup

package_name = 'unicycle_analysis'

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
    description='Runs read from bags, metrics, verdicts and plots of unicycle robot runs',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'analyze = unicycle_analysis.cli:main',
            'compare = unicycle_analysis.compare:main',
        ],
    },
)
