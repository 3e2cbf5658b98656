from glob import glob

from setuptools import find_packages, setup

package_name = 'mocap_bridge'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + glob('config/*.xml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Puppeteer maintainers',
    maintainer_email='maintainers@puppeteer.invalid',
    description='Motion-capture files and recorded bags in, human skeleton URDF and JointState out.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'replay = mocap_bridge.replay_node:main',
            'bag_replay = mocap_bridge.bag_replay_node:main',
            'inspect = mocap_bridge.inspect_cli:main',
        ],
    },
)
