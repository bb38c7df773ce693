"""paraxial works without Mitsuba; importing mitsuba_scenes imports no Mitsuba."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def _run(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=120, check=False)


def test_paraxial_imports_and_works_without_mitsuba() -> None:
    # A meta-path finder that makes `import mitsuba` / `import drjit` fail, as in a venv
    # where they are not installed; then import every paraxial module and use the engine.
    proc = _run(
        """
        import importlib, pkgutil, sys

        class Block:
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("mitsuba", "drjit"):
                    raise ModuleNotFoundError(f"No module named {name!r}")
                return None

        sys.meta_path.insert(0, Block())
        import paraxial
        for m in pkgutil.walk_packages(paraxial.__path__, "paraxial."):
            importlib.import_module(m.name)
        assert abs(paraxial.image_distance(0.25, 0.1) - 0.25 * 0.1 / 0.15) < 1e-15
        assert not any(k.split(".")[0] in ("mitsuba", "drjit") for k in sys.modules)
        print("ok")
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("ok")


def test_importing_mitsuba_scenes_does_not_import_mitsuba() -> None:
    proc = _run(
        """
        import sys
        import mitsuba_scenes
        print("mitsuba" in sys.modules)
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "False"
