from glob import glob

from setuptools import find_packages, setup

package_name = 'puppet_graph'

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
    description=(
        "The puppeteering graph's shared parts: topics, QoS, parameters, trial events, "
        'stream checks, MCAP bags and the trial recorder.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'record = puppet_graph.record_node:main',
            'tf_publisher = puppet_graph.tf_publisher_node:main',
            'live_view = puppet_graph.live_view_node:main',
        ],
    },
)
