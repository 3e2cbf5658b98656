from glob import glob

from setuptools import find_packages, setup

package_name = 'puppet_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Puppeteer maintainers',
    maintainer_email='maintainers@puppeteer.invalid',
    description=(
        'The graph brought up: launch files, run_trials, the offline chain and the report of a '
        'recorded run.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'learn = puppet_bringup.learn_cli:main',
            'run_trials = puppet_bringup.ros_orchestrator:main',
            'report = puppet_bringup.report_cli:main',
        ],
    },
)
