"""Reading a study back and reporting it as a paper would.

- `sessions.analysis.study`: `StudyAnalysis`, a store read back as episodes with their
  dependent measures, questionnaires and user-model versions;
- `sessions.analysis.report`: the paper's statistics, what ``ase-study analyze`` prints;
- `sessions.analysis.figures`: the report's figures (matplotlib);
- `sessions.analysis.report_html`: the self-contained ``report.html``, from the autoescaped
  template ``templates/report.html.j2``;
- `sessions.analysis.simulation_report`: the report of ``ase-study simulate <domain>``.

Imports `sessions.protocol` and `sessions.store`, never `sessions.run`.
"""

from sessions.analysis.study import EpisodeRecord, StudyAnalysis, finite_or_none, mean_se

__all__ = ["EpisodeRecord", "StudyAnalysis", "finite_or_none", "mean_se"]
