"""Package layout that pyproject.toml cannot state declaratively.

The repository keeps the bundled robots and sketches at the top level (``robots/``,
``programs/``), where users find and copy them; installed, they live inside hsl's own namespace
as ``hsl.robots`` and ``hsl.programs`` so that a wheel adds no generic top-level package and
carries the sketches as package data.  Every other setting is in pyproject.toml.
"""

from setuptools import find_namespace_packages, find_packages, setup

# Robot folders without Python code (manifest-only robots, the toy's single module) and the
# sketch folders are namespace packages: list them all so their data files are installed.
BUNDLED = {"hsl.robots": "robots", "hsl.programs": "programs"}
packages = find_packages(include=["hsl", "hsl.*"])
for package, folder in BUNDLED.items():
    packages += [package] + [f"{package}.{p}" for p in
                             find_namespace_packages(folder, exclude=["*__pycache__*"])]

setup(packages=packages, package_dir={"": ".", **BUNDLED})
