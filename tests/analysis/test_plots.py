"""What the plots show a reader: a period-1 section is a point, not round-off blown up
into a cloud; titles name what was swept; histories carry SI units beside the paper's."""

import numpy as np
import pytest

from rocking_monitor.analysis import plots
from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.poincare import section


@pytest.fixture
def figures(monkeypatch):
    kept = []

    def keep(fig, path):
        kept.append(fig)
        return path

    monkeypatch.setattr(plots, '_save', keep)
    return kept


def test_a_period_one_section_is_drawn_as_a_point_not_a_cloud(figures, tmp_path):
    sec = section(Case(A_h=3.0, Omega=10.0), 300, 50)  # a damped (1,1) orbit
    assert np.ptp(sec.theta_norm) < 1e-6  # the samples agree to round-off
    plots.poincare(sec, tmp_path / 'p.png')
    ax = figures[0].axes[0]
    assert np.ptp(ax.get_xlim()) >= plots.MIN_SECTION_SPAN * 0.999
    assert np.ptp(ax.get_ylim()) >= plots.MIN_SECTION_SPAN * 0.999
    assert ax.xaxis.get_major_formatter().get_offset() == ''


def test_a_sweep_title_names_the_swept_range_not_the_base_value():
    from rocking_monitor.cli.analyze import _title
    title = _title(Case(A_h=3.0, Omega=10.0), {'A_h': np.arange(1.0, 5.01, 0.5)})
    assert 'A_h 1..5 (swept)' in title and 'A_h 3.0' not in title
    assert 'Omega 10.0' in title


def test_a_history_has_seconds_degrees_and_metres_beside_the_normalized_axes(figures,
                                                                              tmp_path):
    case = Case(A_h=3.0, A_v=2.5, Omega=10.0, mu_s=0.35, mu_k=0.3)
    res = run(case, 50.0)
    plots.time_history(res, tmp_path / 'h.png', slide=True)
    labels = []
    for ax in figures[0].axes:
        labels += [ax.get_xlabel(), ax.get_ylabel()]
        for child in ax.child_axes:
            labels += [child.get_xlabel(), child.get_ylabel()]
    assert 't [s]' in labels and r'$\theta$ [deg]' in labels and 'net slide [m]' in labels


def test_the_forecast_history_marks_the_forecasts_that_raise_no_alert(tmp_path, monkeypatch):
    """Flagged forecasts (not valid, or members outside the model) are drawn hollow on a
    grey band and named in the legend; the others are not."""
    from rocking_monitor.analysis import forecast_plots
    figures = []
    monkeypatch.setattr(forecast_plots, '_save', lambda fig, path: figures.append(fig) or path)
    t = np.array([60.0, 120.0, 180.0, 240.0])
    p = np.full((4, 2, 3), 0.2)
    flagged = np.array([[True, False], [False, False], [True, True], [False, False]])
    forecast_plots.forecast_history(t, p, p - 0.1, p + 0.1, np.full((4, 2, 3), np.nan),
                                    ['a', 'b'], 30.0, tmp_path / 'f.png', flagged=flagged)
    for i, ax in enumerate(figures[0].axes):
        hollow = [line for line in ax.get_lines() if line.get_markerfacecolor() == 'white']
        assert sorted({x for line in hollow for x in line.get_xdata()}) == list(t[flagged[:, i]])
        assert len(ax.patches) == flagged[:, i].sum()  # one grey band per flagged forecast
    legend = [x.get_text() for x in figures[0].axes[0].get_legend().get_texts()]
    assert 'flagged: no alert' in legend
