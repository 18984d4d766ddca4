"""Studies at scale: many identification problems x starts, resumable, local or on Dask.

``load_study`` reads a study file (:mod:`motionid.study.spec`), ``run_study`` runs or resumes it
(:mod:`motionid.study.runner`) through an executor (:mod:`motionid.study.executors`) into a
results store (:mod:`motionid.study.store`), ``study_status`` tells how far it has got, and
``write_report`` makes the tables, figures and HTML page (:mod:`motionid.study.report`).
"""

from motionid.study.runner import StudyRun, format_status, run_study, study_status
from motionid.study.spec import StudySpec, load_study, parse_study

__all__ = ["StudyRun", "StudySpec", "format_status", "load_study", "parse_study", "run_study",
           "study_status", "write_report"]


def write_report(output, destination=None):
    """Tables, figures and ``report.html`` of a study folder.

    See :func:`motionid.study.report.write_report`.
    """
    from motionid.study.report import write_report as _write

    return _write(output, destination)
