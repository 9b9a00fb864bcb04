"""The exceptions live in baitball.errors; the old import paths keep working."""

import ast
from pathlib import Path

import baitball
from baitball import errors

SRC = Path(baitball.__file__).parent


def _imports(path: Path):
    """(module, level) of every import statement of a file."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            yield node.module or "", node.level, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, 0, []


def test_old_import_paths_name_the_same_classes():
    from baitball.cli import UsageError
    from baitball.config import ConfigError
    from baitball.sweep.backends import SweepError
    from baitball.sweep.store import StoreError
    from baitball.viz.rundata import RunDataError

    assert ConfigError is errors.ConfigError and issubclass(ConfigError, ValueError)
    assert RunDataError is errors.RunDataError and issubclass(RunDataError, ValueError)
    assert UsageError is errors.UsageError
    assert SweepError is errors.SweepError
    assert StoreError is errors.StoreError


def test_errors_imports_nothing_from_the_package():
    for module, level, _ in _imports(SRC / "errors.py"):
        assert level == 0 and not module.startswith("baitball"), module


def test_no_module_but_the_entry_point_imports_the_cli():
    for path in SRC.rglob("*.py"):
        if path.name == "cli.py" and path.parent == SRC:
            continue
        for module, level, names in _imports(path):
            assert not module.endswith("cli") and "cli" not in names, (path.name, module)
