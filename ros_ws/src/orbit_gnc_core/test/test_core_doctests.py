"""Every docstring example (``>>>``) in the orbit_gnc_core package runs and gives what it shows.

Examples are documentation a reader copies; one that drifted from the code (a wrong J2 figure,
an example whose bound no longer held) went unseen until they were run here.
"""
import doctest
import importlib
import pkgutil

import pytest

import orbit_gnc_core


def _modules_with_examples():
    names = []
    for info in pkgutil.walk_packages(orbit_gnc_core.__path__, prefix='orbit_gnc_core.'):
        spec = importlib.util.find_spec(info.name)
        if spec is not None and spec.origin and spec.origin.endswith('.py'):
            with open(spec.origin, encoding='utf-8') as fh:
                if '>>> ' in fh.read():
                    names.append(info.name)
    return names


MODULES = _modules_with_examples()


def test_the_package_has_examples():
    assert MODULES, 'no module with a docstring example found: the scan is broken'


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples_hold(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted > 0, f'{name}: its examples were not collected'
    assert result.failed == 0, f'{name}: {result.failed} of {result.attempted} examples fail'
