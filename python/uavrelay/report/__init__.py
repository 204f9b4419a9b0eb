"""``uavrelay report``: report.md and PNG figures for an experiment folder or archive.

    from uavrelay import report
    report.write_report("results/quick", out="results/quick/report", oracle_episodes=5)

``writer`` computes the report's numbers (with ``uavrelay.analysis``),
``figures`` draws the Fig. 3, 4 and 5 analogues and the learned paths, and
``text`` renders report.md. Definitions: docs/analysis.md.
"""
from .writer import (  # noqa: F401
    PAPER_EPISODES,
    VARIANCE_TARGETS,
    pca_study,
    rollout,
    write_report,
)

__all__ = ["PAPER_EPISODES", "VARIANCE_TARGETS", "pca_study", "rollout", "write_report"]
