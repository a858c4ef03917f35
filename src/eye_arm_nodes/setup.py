"""Package set-up for eye_arm_nodes (ament_python)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'eye_arm_nodes'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml') + glob('config/*.xml')
         + glob('config/*.json')),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.*')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    extras_require={'test': ['pytest']},
    maintainer='Robot apprentice maintainers',
    maintainer_email='apprentice@example.org',
    description='The robot apprentice node graph: cameras, arms, eye-arm neuron, TINMAN.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'camera = eye_arm_nodes.nodes.camera:main',
            'master_arm = eye_arm_nodes.nodes.master_arm:main',
            'rtx_driver = eye_arm_nodes.nodes.rtx_driver:main',
            'eye_arm_neuron = eye_arm_nodes.nodes.eye_arm_neuron:main',
            'tinman = eye_arm_nodes.nodes.tinman:main',
            'recorder = eye_arm_nodes.nodes.recorder:main',
            'arm_state_publisher = eye_arm_nodes.nodes.arm_state_publisher:main',
            'sim_clock = eye_arm_nodes.nodes.sim_clock:main',
            'bringup = eye_arm_nodes.supervision.bringup:main',
            'apprentice_scenario = eye_arm_nodes.job.apprentice_scenario:main',
            'experiments = eye_arm_nodes.experiments.cli:main',
        ],
    },
)
