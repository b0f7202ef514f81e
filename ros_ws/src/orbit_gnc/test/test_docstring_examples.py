"""Every docstring example (``>>>``) in both packages, orbit_gnc_core and orbit_gnc, runs and
gives what it shows.

Examples are documentation a reader copies; one that drifted from the code (a wrong J2 figure,
an example whose bound no longer held) went unseen until they were run here. One test file for
both packages: it lives beside the ROS package's tests, which may import either.
"""
import doctest
import importlib
import pkgutil

import pytest

import orbit_gnc
import orbit_gnc_core

PACKAGES = (orbit_gnc_core, orbit_gnc)


def _modules_with_examples():
    names = []
    for package in PACKAGES:
        for info in pkgutil.walk_packages(package.__path__, prefix=package.__name__ + '.'):
            spec = importlib.util.find_spec(info.name)
            if spec is not None and spec.origin and spec.origin.endswith('.py'):
                with open(spec.origin, encoding='utf-8') as fh:
                    if '>>> ' in fh.read():
                        names.append(info.name)
    return names


MODULES = _modules_with_examples()


@pytest.mark.parametrize('package', [p.__name__ for p in PACKAGES])
def test_each_package_has_examples(package):
    assert any(m.startswith(package + '.') for m in MODULES), f'no example found in {package}: the scan is broken'


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples_hold(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted > 0, f'{name}: its examples were not collected'
    assert result.failed == 0, f'{name}: {result.failed} of {result.attempted} examples fail'
