from glob import glob

from setuptools import find_packages, setup

package_name = 'retarget_core'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/skeleton_maps', glob('config/skeleton_maps/*.yaml')),
        ('share/' + package_name + '/config/robots', glob('config/robots/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Puppeteer maintainers',
    maintainer_email='maintainers@puppeteer.invalid',
    description="Maps the human skeleton onto the robot's joints (orientation matching, torso triangle, two solution tracks through the shoulder's gimbal lock).",
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'retarget = retarget_core.retarget_cli:main',
            'ik_mapper = retarget_core.ik_mapper_node:main',
        ],
    },
)
