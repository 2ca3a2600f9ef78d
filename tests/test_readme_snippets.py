"""The README's Python snippets run as written, each as a script file in its own process
(as a user pastes them); a sweep script without the `__main__` guard stops with a message
that says so instead of `BrokenProcessPool`."""

import pathlib
import re
import subprocess
import sys
import textwrap

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SNIPPETS = re.findall(r'```python\n(.*?)```', (ROOT / 'README.md').read_text(), re.DOTALL)


def test_the_readme_has_its_snippets():
    assert len(SNIPPETS) >= 2
    assert any('bifurcation' in s for s in SNIPPETS)


@pytest.mark.timeout(600)
@pytest.mark.parametrize('k', range(len(SNIPPETS)))
def test_a_readme_snippet_runs_as_a_script(k, tmp_path):
    script = tmp_path / f'snippet{k}.py'
    script.write_text(SNIPPETS[k])
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=580)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    if 'diagram.save' in SNIPPETS[k]:
        assert (tmp_path / 'fig.npz').stat().st_size > 0


@pytest.mark.timeout(300)
def test_a_sweep_script_without_the_guard_is_told_what_to_add(tmp_path):
    script = tmp_path / 'unguarded.py'
    script.write_text(textwrap.dedent('''
        from rocking_monitor.analysis.case import Case
        from rocking_monitor.analysis.sweep import RunLengths, bifurcation
        bifurcation(Case(Omega=10.0), 'A_h', [1.0, 2.0, 3.0], RunLengths(5, 5), workers=2)
    '''))
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=280)
    assert proc.returncode != 0
    assert 'if __name__ == "__main__":' in proc.stderr
