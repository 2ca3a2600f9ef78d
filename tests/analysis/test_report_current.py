"""The committed paper report is the output of the code as it stands: the runs it rests on
give the bits recorded beside it (docs/paper_fingerprint.json, written by ``make report``),
so a change that moves a result fails here and names the figure, and a refactor that moves
none leaves the report current."""

import importlib.util
import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPORT = ROOT / 'docs' / 'paper_reproduction.md'


def _tool(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / 'tools' / f'{name}.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.timeout(300)
def test_the_runs_the_report_rests_on_give_the_recorded_bits():
    fp = _tool('report_fingerprint')
    recorded = json.loads(fp.FINGERPRINT.read_text())
    got = fp.fingerprint()
    assert set(got) == set(recorded), 'the figures or laws changed: run `make report`'
    moved = sorted(k for k in got if got[k] != recorded[k])
    assert not moved, (f'the results of Fig. {", Fig. ".join(moved)} changed: '
                       'run `make report` and commit docs/')


def test_the_fingerprint_tells_a_round_off_change_of_a_chaotic_case():
    """A change of 1e-12 in the amplitude of the chaotic Fig. 3 changes its hash: the
    fingerprint sees a change of a step's round-off, not only of a verdict."""
    from rocking_monitor.analysis.paper import FIGURES
    fp = _tool('report_fingerprint')
    fig3 = next(f for f in FIGURES if f.number == '3')
    case = fig3.base.with_(rocking_impact=fig3.laws[0])
    assert fp.case_hash(case) == fp.case_hash(case)
    assert fp.case_hash(case) != fp.case_hash(case.with_(A_h=case.A_h * (1 + 1e-12)))


def test_the_committed_verdicts_are_the_report_s():
    """docs/paper_verdicts.json (what another machine's reproduction is compared with) comes
    from the same run as the report, and holds each of its verdicts."""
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
    from rocking_monitor.analysis.paper import Settings
    writer = _tool('write_report')
    assert writer.MEMBERS == Settings().members
    first_ends = Settings().member_start + 2 * Settings().members  # doubled where borderline
    assert writer.SECOND_START >= first_ends
