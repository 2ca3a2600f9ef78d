"""The committed paper report is the output of the code as it stands: it names the commit
it was computed at, and no change to the model core or the analysis came after it."""

import pathlib
import re
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPORT = ROOT / 'docs' / 'paper_reproduction.md'


def _git(*args):
    return subprocess.run(['git', *args], cwd=ROOT, capture_output=True, text=True)


@pytest.mark.skipif(shutil.which('git') is None or not (ROOT / '.git').exists(),
                    reason='needs the git history')
def test_the_committed_report_is_not_older_than_the_code_it_reports_on():
    match = re.search(r'report-commit: ([0-9a-f]{40})', REPORT.read_text())
    assert match, 'docs/paper_reproduction.md does not name its commit (run make report)'
    report_commit = match.group(1)
    if _git('cat-file', '-e', f'{report_commit}^{{commit}}').returncode != 0:
        pytest.skip('a shallow clone: the report\'s commit is not in the history')
    last = _git('log', '-1', '--format=%H', '--', 'rocking_monitor/core',
                'rocking_monitor/analysis', 'tools/write_report.py').stdout.strip()
    newer = _git('merge-base', '--is-ancestor', last, report_commit).returncode == 0
    assert newer, (f'core/, analysis/ or the report writer changed in {last[:12]}, after the '
                   f'report\'s commit '
                   f'{report_commit[:12]}: run `make report` and commit docs/')


def test_the_committed_verdicts_are_the_report_s():
    """docs/paper_verdicts.json (what another machine's reproduction is compared with) comes
    from the same run as the report, and holds each of its verdicts."""
    import json
    verdicts = json.loads((ROOT / 'docs' / 'paper_verdicts.json').read_text())
    report = REPORT.read_text()
    assert verdicts['commit'] == re.search(r'report-commit: ([0-9a-f]{40})', report).group(1)
    assert verdicts['member_start'] == 0 and verdicts['members'] >= 12
    main = [v for v in verdicts['verdicts'] if v['figure'] != 'sliding chaos'
            and 'transient x2' not in v['law']]
    assert len(main) >= 40
    for v in main:
        assert f'**{v["verdict"]}**: {v["measured"]}' in report, v


def test_the_report_s_second_set_shares_no_realization_with_the_first():
    """The second set starts past every member the first can have, extensions included."""
    import importlib.util

    from rocking_monitor.analysis.paper import Settings
    spec = importlib.util.spec_from_file_location('write_report',
                                                  ROOT / 'tools' / 'write_report.py')
    writer = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(writer)
    assert writer.MEMBERS == Settings().members
    first_ends = Settings().member_start + 2 * Settings().members  # doubled where borderline
    assert writer.SECOND_START >= first_ends
