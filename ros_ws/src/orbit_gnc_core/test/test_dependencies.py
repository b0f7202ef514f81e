"""Every third-party module a package imports is declared: setup.py install_requires and package.xml.

Static (``ast``): the import statements of every module of the package, at any depth (the
lazy imports inside functions too), against the literal ``install_requires`` list of its
setup.py, and against the ``<exec_depend>`` keys (or a ``pip-only`` comment naming it) of
its package.xml.  Nothing is imported or installed.
"""
import ast
import re
import sys
from pathlib import Path
from xml.etree import ElementTree

import pytest

SRC = Path(__file__).resolve().parents[2]           # ros_ws/src
PACKAGES = ('orbit_gnc_core', 'orbit_gnc')

# import name -> distribution name, where they differ; a dotted key matches that module and
# its submodules and wins over the top-level name (``dask.distributed`` is the distributed
# distribution's, although the dask distribution owns the ``dask`` package).
DISTRIBUTION = {'yaml': 'pyyaml', 'dask.distributed': 'distributed', 'foxglove': 'foxglove-sdk'}
# distribution -> rosdep key, where it is not the distribution's own name (ROS packages are)
ROSDEP = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'pyyaml': 'python3-yaml',
          'matplotlib': 'python3-matplotlib', 'numba': 'python3-numba', 'tqdm': 'python3-tqdm',
          'rosbags': 'python3-rosbags-pip'}


def normalise(name: str) -> str:
    """PEP 503 name: case and runs of ``-_.`` do not matter."""
    return re.sub(r'[-_.]+', '-', name).lower()


def distribution_of(module: str) -> str:
    parts = module.split('.')
    for k in range(len(parts), 0, -1):
        dotted = '.'.join(parts[:k])
        if dotted in DISTRIBUTION:
            return DISTRIBUTION[dotted]
    return parts[0]


def third_party_imports(package: str) -> dict:
    """{distribution: ['file:line', ...]} of the package's absolute imports outside stdlib and itself."""
    root = SRC / package / package
    found = {}
    for path in sorted(root.rglob('*.py')):
        tree = ast.parse(path.read_text(encoding='utf-8'), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                modules = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                modules = [node.module] + [f'{node.module}.{alias.name}' for alias in node.names]
            else:
                continue
            dists = {normalise(distribution_of(m)) for m in modules
                     if m.split('.')[0] not in sys.stdlib_module_names and m.split('.')[0] != package}
            for dist in sorted(dists):
                found.setdefault(dist, []).append(f'{path.relative_to(SRC)}:{node.lineno}')
    return found


def install_requires(package: str) -> set:
    """Distribution names of the literal ``install_requires=[...]`` of the package's setup.py."""
    tree = ast.parse((SRC / package / 'setup.py').read_text(encoding='utf-8'))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, 'id', None) == 'setup':
            for kw in node.keywords:
                if kw.arg == 'install_requires':
                    reqs = ast.literal_eval(kw.value)
                    return {normalise(re.match(r'[A-Za-z0-9][A-Za-z0-9._-]*', r.strip()).group(0))
                            for r in reqs}
    raise AssertionError(f'{package}/setup.py: no literal install_requires in setup()')


def package_xml(package: str) -> tuple[set, str]:
    """(exec_depend keys, the text of every comment) of the package's package.xml."""
    text = (SRC / package / 'package.xml').read_text(encoding='utf-8')
    keys = {e.text.strip() for e in ElementTree.fromstring(text).iter('exec_depend')}
    return keys, ' '.join(re.findall(r'<!--(.*?)-->', text, flags=re.S))


def test_import_names_map_to_distributions():
    assert distribution_of('yaml') == 'pyyaml'
    assert distribution_of('dask.distributed') == 'distributed'
    assert distribution_of('dask') == 'dask'
    assert distribution_of('matplotlib.pyplot') == 'matplotlib'
    assert normalise('PyYAML') == normalise('pyyaml')


@pytest.mark.parametrize('package', PACKAGES)
def test_every_import_is_in_install_requires(package):
    if not (SRC / package).is_dir():
        pytest.skip(f'{package} not in this checkout')
    declared = install_requires(package)
    missing = {d: w[:3] for d, w in third_party_imports(package).items() if d not in declared}
    assert not missing, f'{package}/setup.py install_requires lacks {missing} (distribution: first imports)'


@pytest.mark.parametrize('package', PACKAGES)
def test_every_import_is_in_package_xml(package):
    if not (SRC / package).is_dir():
        pytest.skip(f'{package} not in this checkout')
    keys, comments = package_xml(package)
    keys = {normalise(k) for k in keys}
    pip_only = {normalise(name) for names in re.findall(r'pip-only:([^()]*)', comments)
                for name in re.findall(r'[A-Za-z0-9][A-Za-z0-9._-]*', names)}
    missing = [f'{dist} (rosdep key {ROSDEP.get(dist, dist)})' for dist in third_party_imports(package)
               if normalise(ROSDEP.get(dist, dist)) not in keys and dist not in pip_only]
    assert not missing, (f'{package}/package.xml has no <exec_depend> (nor a "pip-only: ..." comment) '
                         f'for {missing}')


@pytest.mark.parametrize('package', PACKAGES)
def test_scan_sees_the_known_imports(package):
    """The scan itself works: it finds a few imports known to be there, lazy ones included."""
    if not (SRC / package).is_dir():
        pytest.skip(f'{package} not in this checkout')
    found = third_party_imports(package)
    expected = {'orbit_gnc_core': {'numpy', 'numba', 'matplotlib', 'distributed'},
                'orbit_gnc': {'rclpy', 'mcap', 'orbit-gnc-core'}}[package]
    assert expected <= set(found), sorted(found)
