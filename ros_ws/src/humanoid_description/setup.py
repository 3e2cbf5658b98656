from glob import glob

from setuptools import find_packages, setup

package_name = 'humanoid_description'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/urdf', glob('urdf/*.urdf')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Puppeteer maintainers',
    maintainer_email='maintainers@puppeteer.invalid',
    description='The robots the graph drives, as data: URDF, YAML and limits.',
    license='Apache-2.0',
)
