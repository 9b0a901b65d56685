from setuptools import find_packages, setup

package_name = 'unicycle_experiments'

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
    description='Campaigns and friction experiments of the unicycle robot',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'campaign = unicycle_experiments.campaign_cli:main_entry',
            'friction_table = unicycle_experiments.friction_eval:main',
            'friction_figures = unicycle_experiments.friction_figures:main',
            'friction_train = unicycle_experiments.friction_train:main_entry',
        ],
    },
)
