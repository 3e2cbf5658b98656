from glob import glob

from setuptools import find_packages, setup

package_name = 'db_sim_robot'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/plant', glob('config/plant/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Puppeteer maintainers',
    maintainer_email='maintainers@puppeteer.invalid',
    description='MuJoCo simulation of the Sarcos DB humanoid upper body: PD servo plus feedforward torque.',
    license='Apache-2.0',
    entry_points={'console_scripts': ['db_sim = db_sim_robot.db_sim_node:main']},
)
