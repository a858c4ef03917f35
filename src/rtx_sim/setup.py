"""Package set-up for rtx_sim (ament_python)."""
from setuptools import find_packages, setup

PACKAGE = 'rtx_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['models/*.xml', 'models/*/*.xml', 'models/*/*.md',
                           'models/*/assets/*']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools', 'numpy', 'mujoco', 'opencv-python-headless'],
    zip_safe=False,
    extras_require={'test': ['pytest']},
    maintainer='Robot apprentice maintainers',
    maintainer_email='apprentice@example.org',
    description='MuJoCo models of the UMI RTX and a human arm, cameras and the robot eye.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'contact_sheet = rtx_sim.contact_sheet:main',
        ],
    },
)
