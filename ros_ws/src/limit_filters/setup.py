from glob import glob

from setuptools import find_packages, setup

package_name = 'limit_filters'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Puppeteer maintainers',
    maintainer_email='maintainers@puppeteer.invalid',
    description='Joint-limit scaling and the forward/backward velocity limiter, offline and streaming with a lookahead buffer.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'limit = limit_filters.limit_cli:main',
            'joint_limit_scaler = limit_filters.joint_limit_scaler_node:main',
            'velocity_limiter = limit_filters.velocity_limiter_node:main',
        ],
    },
)
