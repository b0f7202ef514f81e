"""Every ``orbit-gnc`` subcommand answers --help, and bad experiment options fail in one line."""
import subprocess
import sys

import pytest

from orbit_gnc.cli.main import main

COMMANDS = ['experiment', 'experiment leo', 'experiment geo', 'launch', 'topic', 'topic list', 'topic echo',
            'topic hz', 'topic info', 'node', 'node list', 'param', 'param list', 'param get', 'param set',
            'bag', 'bag info', 'bag play', 'bag recover', 'bag metrics', 'bag plot', 'bag export',
            'bag compare', 'tune', 'campaign']


@pytest.mark.parametrize('command', COMMANDS)
def test_help(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main(command.split() + ['--help'])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f'usage: orbit-gnc {command.split()[0]}')


def test_top_level_help_lists_every_command(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    for name in ('experiment', 'launch', 'topic', 'node', 'param', 'bag', 'tune', 'campaign'):
        assert name in out
    assert 'not available' not in out


@pytest.mark.parametrize('args, text', [
    (['--altitude', '5'], '--altitude=5.0 km is invalid: allowed [150, 2000] km'),
    (['--dt', '0'], '--dt=0.0 s is invalid: allowed [0.1, 3600] s'),
])
def test_experiment_leo_refuses_bad_values_in_one_line(tmp_path, args, text):
    proc = subprocess.run([sys.executable, '-m', 'orbit_gnc.cli.main', 'experiment', 'leo', '--out',
                           str(tmp_path), '--quiet'] + args, capture_output=True, text=True)
    assert proc.returncode != 0
    assert proc.stderr.strip() == text
    assert not (tmp_path / 'results.json').exists()
