from setuptools import Extension, find_packages, setup

# The compiled hot path of the plant (unicycle_plant/_kernels.c, issue 13): no
# fused multiply-add contraction, no sin/cos -> sincos rewrite, no fast-math, so that its
# results are bit-identical to the Python reference (test/test_kernels.py).
KERNELS = Extension(
    'unicycle_plant._kernels', ['unicycle_plant/_kernels.c'],
    depends=['unicycle_plant/_threebody_rk4.h'],
    extra_compile_args=['-O2', '-ffp-contract=off', '-fno-fast-math', '-fno-builtin-sin',
                        '-fno-builtin-cos', '-fno-builtin-sincos'])

package_name = 'unicycle_plant'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    # the C sources beside the module: the translation's up-to-date test reads the header
    package_data={package_name: ['py.typed', '_kernels.c', '_threebody_rk4.h']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    ext_modules=[KERNELS],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Unicycle developers',
    maintainer_email='dev@unicycle-robot.org',
    description='Plant and sensor emulator of the unicycle robot',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'plant = unicycle_plant.plant_node:main',
        ],
    },
)
