"""ament_python package deltawing_bringup: The ./rig CLI, launcher, recorder, replay, compare, Rerun bridge."""
from glob import glob

from setuptools import find_packages, setup

setup(name=(NAME := 'deltawing_bringup'), version='0.1.0', packages=find_packages(exclude=['test']), install_requires=['setuptools'], zip_safe=True,
      data_files=[('share/ament_index/resource_index/packages', ['resource/' + NAME]), ('share/' + NAME, ['package.xml'])]
      + [(f'share/{NAME}/{d}', glob(f'{d}/*.yaml')) for d in ('config', 'scenarios')], description='The ./rig CLI, launcher, recorder, replay, compare, Rerun bridge.',
      maintainer='deltawing-rig maintainers', maintainer_email='maintainers@deltawing-rig.org', license='Apache-2.0',
      entry_points={'console_scripts': ['rig = deltawing_bringup.cli:main']})
