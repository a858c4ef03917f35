"""Package set-up for fuzzy_core (ament_python)."""
from setuptools import find_packages, setup

PACKAGE = 'fuzzy_core'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools', 'numpy'],
    zip_safe=True,
    extras_require={'test': ['pytest']},
    maintainer='Robot apprentice maintainers',
    maintainer_email='apprentice@example.org',
    description='Fuzzy neural theory (t-norms, S-T neurons, FRE solvers) in numpy.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'reproduce = fuzzy_core.reproduce.cli:main',
        ],
    },
)
