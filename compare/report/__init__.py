"""The validation report: run every part and write ``index.html`` + ``metrics.json``.

See :func:`build_report`; the HTML is rendered from Jinja2 templates in ``templates/``.
"""

from .builder import DEFAULT_PARTS, PartEntry, PartSpec, Report, build_report, format_report_summary

__all__ = ["DEFAULT_PARTS", "PartEntry", "PartSpec", "Report", "build_report",
           "format_report_summary"]
