"""mitsuba_scenes.variants: clean fallback cuda -> llvm -> scalar, and no import side effects."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from mitsuba_scenes.variants import ENV_VAR, PREFERENCE, select_variant

pytestmark = pytest.mark.mitsuba


@pytest.fixture(autouse=True)
def _no_env_override(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)


def test_environment_variable_picks_the_variant(monkeypatch):
    import mitsuba as mi

    monkeypatch.setenv(ENV_VAR, "scalar_rgb")
    choice = select_variant()
    assert choice.name == "scalar_rgb" and mi.variant() == "scalar_rgb"
    assert ENV_VAR in choice.reason


def test_submodules_import_without_mitsuba_or_variant():
    code = textwrap.dedent("""
        import sys
        import mitsuba_scenes.variants, mitsuba_scenes.build, mitsuba_scenes.render
        import mitsuba_scenes.exr
        print("mitsuba" in sys.modules)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "False"


def test_select_variant_returns_a_working_variant():
    import mitsuba as mi

    choice = select_variant()
    assert choice.name in PREFERENCE
    assert mi.variant() == choice.name
    # every variant tried before the chosen one has a recorded reason
    for name in PREFERENCE[: PREFERENCE.index(choice.name)]:
        assert choice.skipped[name]


def test_select_variant_falls_back_when_backends_fail(monkeypatch):
    import mitsuba as mi

    real = mi.set_variant

    def failing(name, *args, **kwargs):
        if name.startswith(("cuda", "llvm")):
            raise ImportError(f"simulated failure of {name}")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(mi, "set_variant", failing)
    choice = select_variant()
    assert choice.name == "scalar_rgb"
    assert mi.variant() == "scalar_rgb"
    assert "simulated failure of llvm_ad_rgb" in choice.skipped["llvm_ad_rgb"]
    assert "simulated failure of cuda_ad_rgb" in choice.skipped["cuda_ad_rgb"]


def test_select_variant_preferred_and_errors(monkeypatch):
    import mitsuba as mi

    assert select_variant("scalar_rgb").name == "scalar_rgb"
    with pytest.raises(ValueError, match="not compiled"):
        select_variant("no_such_variant")
    with pytest.raises(TypeError):
        select_variant(3)  # type: ignore[arg-type]

    def failing(name, *args, **kwargs):
        raise ImportError("boom")

    monkeypatch.setattr(mi, "set_variant", failing)
    with pytest.raises(RuntimeError, match="boom"):
        select_variant("scalar_rgb")
    with pytest.raises(RuntimeError, match="no Mitsuba variant worked"):
        select_variant()


def test_old_libllvm_is_refused_before_it_can_abort_a_render(monkeypatch):
    # With libLLVM 15, llvm_ad_rgb sets and evaluates small arrays but aborts the process on
    # the first render; select_variant must skip it (and say why) instead of choosing it.
    import drjit as dr
    import mitsuba as mi

    monkeypatch.setattr(dr.detail, "llvm_version", lambda: (15, 0, 6))
    choice = select_variant()
    assert not choice.name.startswith("llvm")
    assert mi.variant() == choice.name
    llvm = [n for n in PREFERENCE if n.startswith("llvm")]
    assert llvm and all("libLLVM 15.0.6" in choice.skipped[n] for n in llvm)
    with pytest.raises(RuntimeError, match="libLLVM >= 16"):
        select_variant(llvm[0])
