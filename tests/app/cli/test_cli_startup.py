"""check-gains' start-up: the CLI imports a command's module only when that command
runs, and what ``check-gains --no-coupled`` loads is what its checks need (no numpy.ma, no
other command's module, no importlib.resources). Its time is measured in
``benchmarks/check_gains.py --against DIR``, not here."""

from __future__ import annotations

import subprocess
import sys

from umbilical_design.app.cli import COMMANDS, main

from tests.conftest import REPO


def test_every_lazy_command_resolves_to_a_command_of_that_name():
    assert set(main.commands) == set(COMMANDS)
    for name in COMMANDS:
        assert main.commands[name].name == name
        assert main.get_command(None, name) is main.commands[name]
    assert main.get_command(None, "no-such-command") is None


def test_check_gains_loads_only_what_its_checks_need():
    # measured beyond what `import numpy` loads by itself (numpy < 2 imports numpy.ma eagerly)
    probe = ("import sys\nimport numpy\nbase = set(sys.modules)\nfrom umbilical_design.app.cli import main\n"
             "try:\n    main(['check-gains', '--no-coupled', 'examples/gains.toml'])\nexcept SystemExit as e:\n"
             "    code = e.code\n"
             "print('EXIT', code)\n"
             "print('LOADED', *sorted(m for m in set(sys.modules) - base if m == 'numpy.ma' or m.split('.')[0] in ('matplotlib',"
             " 'sympy', 'casadi', 'scipy', 'control') or m.startswith(('umbilical_design.app.cli.', 'importlib.resources'))))\n")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO, timeout=120).stdout
    lines = out.strip().splitlines()
    assert "EXIT 0" in lines, out
    loaded = lines[-1].split()[1:]
    assert loaded == ["umbilical_design.app.cli.check_gains", "umbilical_design.app.cli.support"], loaded
