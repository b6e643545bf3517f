"""Package list for setuptools (the metadata is in pyproject.toml).

The repository keeps its robot, scenario and job files at the top level, in
``environments/``; the wheel carries them as package data under ``planner/environments``
(found by ``planner.shipped``), with the same tree so their relative paths hold. The
viewer's assets (``planner/viz/assets/``: vendored three.js, its licence, the page
template, script and style) ship as package data of ``planner.viz``.
"""

from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["planner", "planner.*"]) + ["planner.environments"],
    package_dir={"planner.environments": "environments"},
    package_data={"planner.environments": ["robots/*.toml", "scenarios/*.toml", "jobs/*.toml"],
                  "planner.viz": ["assets/*"]},  # the viewer's three.js, script, style and page template
)
