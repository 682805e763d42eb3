"""ament_python package delta_wing_sim: Aeroelastic ROM plant, batch analyses and node."""
from glob import glob

from setuptools import find_packages, setup

setup(name=(NAME := 'delta_wing_sim'), version='0.1.0', packages=find_packages(exclude=['test']), install_requires=['setuptools'], zip_safe=True,
      data_files=[('share/ament_index/resource_index/packages', ['resource/' + NAME]), ('share/' + NAME, ['package.xml'])]
      + [(f'share/{NAME}/{d}', glob(f'{d}/*.yaml')) for d in ('config', 'scenarios')], description='Aeroelastic ROM plant, batch analyses and node.',
      maintainer='deltawing-rig maintainers', maintainer_email='maintainers@deltawing-rig.org', license='Apache-2.0',
      entry_points={'console_scripts': ['delta_wing_sim_node = delta_wing_sim.node:main']})
