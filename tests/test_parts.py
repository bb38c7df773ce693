"""compare.parts: the shared one-line check format used by every command and the report."""

from __future__ import annotations

from compare.parts import Check, PartResult, format_check, format_summary


def test_format_check_marks_failures_and_non_finite_values() -> None:
    bad = Check("gain", "fitted gain", float("nan"), "|x| <= 1%", False, unit="rel")
    good = Check("ssim", "SSIM", 0.98765, ">= 0.97", True)
    assert format_check(bad, "crosscheck.gain") == (
        "  [FAIL] crosscheck.gain: n/a rel (tolerance |x| <= 1%)")
    assert format_check(good) == "  [PASS] ssim: 0.9877 (tolerance >= 0.97)"
    text = format_summary(PartResult("x", "Part X", checks=[good, bad], seconds=1.25))
    assert text.splitlines() == ["Part X (1.2 s)", format_check(good), format_check(bad)]
