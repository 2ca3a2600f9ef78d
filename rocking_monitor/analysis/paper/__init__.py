"""Reproduce the paper's figures 2, 3 and 5-16 and set its findings beside ours.

Each figure is run with the spec's default impact law (``housner``: the impulse law at the
new corner, exact e_H) and with the paper-literal one (``paper``, spec D2b); the undamped
figures (e = 1) use ``undamped`` only, where the two coincide in intent. Every stated finding
is checked by a rule written out beside it, and the report says which law reproduces it.
Figure 4 (the overturning twin of Fig. 3) is run too, since the paper's point about
sensitivity is made by the pair.

The parts: ``figures`` (each figure's case or sweep and the findings the paper states, each
with its rule), ``rules`` (the checks), ``runs`` (a case as an ensemble, a sweep as a
bifurcation diagram), ``shares`` (a finding judged over an ensemble), ``judging`` (every
finding of an outcome), ``summaries`` (what an ensemble or a sweep did, in a sentence), the
two studies ``horizon`` and ``sliding_chaos``, ``report`` (run everything, write the report
and the verdicts) and ``compare`` (two reproductions' verdicts). The names below are what the
command line and the tools use.
"""

from rocking_monitor.analysis.paper.compare import VERDICTS, compare_verdicts
from rocking_monitor.analysis.paper.figures import FIGURES, HELPERS
from rocking_monitor.analysis.paper.report import reproduce, write_verdicts
from rocking_monitor.analysis.paper.runs import Settings, case_run

__all__ = ['FIGURES', 'HELPERS', 'VERDICTS', 'Settings', 'case_run', 'compare_verdicts',
           'reproduce', 'write_verdicts']
