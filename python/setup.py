"""lcebeam: the Python package over the shared library liblcebeam.so (include/lcebeam.h).

`make python` copies build/liblcebeam.so.MAJOR into lcebeam/ and installs with
`python3 -m pip install --no-build-isolation --no-index ./python`; without that copy the
package finds the library through $LCEBEAM_LIB or the system's (make install).
"""
import os
import re

from setuptools import setup

here = os.path.dirname(os.path.abspath(__file__))
version = open(os.path.join(here, "..", "VERSION")).read().strip() if os.path.exists(
    os.path.join(here, "..", "VERSION")) else "0"
libs = [f for f in os.listdir(os.path.join(here, "lcebeam")) if re.match(r"liblcebeam\.so\.\d+$", f)]

setup(
    name="lcebeam",
    version=version,
    description="photo-actuated liquid-crystal-elastomer beams under light (over liblcebeam)",
    packages=["lcebeam"],
    package_data={"lcebeam": libs},
    python_requires=">=3.9",
    # NumPy: Debian's python3-numpy (make deps-python); not a pip requirement, nothing is fetched
    zip_safe=False,
)
