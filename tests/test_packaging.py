"""The wheel ships every subpackage: pyproject's explicit package list must name each folder of
formopt/ that holds an __init__.py (formopt.design was once missing: a non-editable install had no
formopt/design and every solve failed)."""
from pathlib import Path
import tomllib

ROOT = Path(__file__).resolve().parents[1]


def _project():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_every_subpackage_is_in_the_package_list():
    listed = set(_project()["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "formopt").rglob("__init__.py")}
    assert found - listed == set(), f"add to [tool.setuptools] packages: {sorted(found - listed)}"


def test_shipped_data_folders_are_packaged():
    """configs/, problems/ and problems/sweeps/ ship as package data (formopt list finds them)."""
    cfg = _project()["tool"]["setuptools"]
    dirs = cfg["package-dir"]
    for pkg, folder in (("formopt.configs", "configs"), ("formopt.problems", "problems"),
                        ("formopt.problems.sweeps", "problems/sweeps")):
        assert dirs[pkg] == folder and pkg in cfg["packages"]
        assert list((ROOT / folder).glob("*.yaml")), folder
