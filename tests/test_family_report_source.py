"""The report's light-field family section reads the benchmark's committed results.

When the file cannot be found the section silently falls back to a small slice run in the
report (a different, much weaker measurement), so the path is checked here: moving the module
(issue 31's restructure did) must not change which measurement the report shows.
"""

import json

from compare.parts.light_field.family_report import BENCH_JSON


def test_bench_results_file_is_found_from_the_module():
    assert BENCH_JSON.is_file(), f"{BENCH_JSON} missing: the report would fall back to a slice"
    data = json.loads(BENCH_JSON.read_text())
    assert data, "the benchmark results file is empty"


def test_resolution_results_file_is_found_from_the_module():
    from compare.parts.light_field.bench_results import RESOLUTION_JSON

    assert RESOLUTION_JSON.is_file(), f"{RESOLUTION_JSON} missing: Part 4 would say 'not run'"
    summary = json.loads(RESOLUTION_JSON.read_text())["summary"]
    assert {"naive", "today", "model"} <= set(summary)
