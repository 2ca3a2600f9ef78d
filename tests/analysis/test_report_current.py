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
    from rocking_monitor.analysis.paper.shares import cell
    for v in main:
        assert f'**{v["verdict"]}**: {cell(v["measured"])}' in report, v


def test_the_report_s_second_set_shares_no_realization_with_the_first():
    """The second set starts past every member the first can have, extensions included."""
    from rocking_monitor.analysis.paper import Settings
    writer = _tool('write_report')
    assert writer.MEMBERS == Settings().members
    first_ends = Settings().member_start + 2 * Settings().members  # doubled where borderline
    assert writer.SECOND_START >= first_ends


def test_the_report_s_figures_go_to_docs_reduced_and_the_links_follow(tmp_path):
    """make report copies each linked PNG beside the report (at most 1000 px wide, a
    palette image), drops figures no longer linked, and points the links there."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from PIL import Image
    wr = _tool('write_report')
    source, docs = tmp_path / 'build', tmp_path / 'paper_figures'
    source.mkdir()
    docs.mkdir()
    (docs / 'stale.png').write_bytes(b'old')
    fig, ax = plt.subplots(figsize=(16, 8), dpi=100)
    ax.plot([0, 1], [0, 1])
    fig.savefig(source / 'fig9b_housner.png')
    plt.close(fig)
    body = '| a | table |\n\n![Fig. 9b housner](fig9b_housner.png)\n\ntext\n'
    out = wr.publish_figures(body, source, docs)
    assert '![Fig. 9b housner](paper_figures/fig9b_housner.png)' in out
    assert '| a | table |' in out and out.endswith('text\n')
    with Image.open(docs / 'fig9b_housner.png') as im:
        assert im.width == wr.FIGURE_WIDTH and im.height == 500 and im.mode == 'P'
    assert not (docs / 'stale.png').exists()


def test_the_committed_report_opens_with_its_summary_and_shows_its_figures():
    """What a researcher reads first: the summary, then the paper's numbers beside ours;
    every figure linked is committed beside the report."""
    text = REPORT.read_text()
    sections = re.findall(r'^## (.+)$', text, flags=re.MULTILINE)
    assert sections[:2] == ['Summary', "The paper's numbers beside ours"]
    links = re.findall(r'^!\[[^\]]*\]\(([^)]+)\)$', text, flags=re.MULTILINE)
    assert len(links) >= 20
    for link in links:
        assert (REPORT.parent / link).is_file(), link
