from glob import glob

from setuptools import find_packages, setup

package_name = 'tracking_learner'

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
    description='Feedforward torque learning from one trial to the next, and how well the robot followed.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'learner = tracking_learner.learner_node:main',
        ]
    },
)
