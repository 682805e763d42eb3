"""ament_python package deltawing_contract: the graph contract (topics, QoS, stamps, status, parameters, limits)."""
from setuptools import setup

setup(name=(NAME := 'deltawing_contract'), version='0.1.0', packages=[NAME], install_requires=['setuptools'], zip_safe=True, license='Apache-2.0',
      data_files=[('share/ament_index/resource_index/packages', ['resource/' + NAME]), ('share/' + NAME, ['package.xml'])],
      maintainer='deltawing-rig maintainers', maintainer_email='maintainers@deltawing-rig.org', description=__doc__)
