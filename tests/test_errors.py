"""The exceptions live in baitball.errors; the old import paths keep working."""

import ast
from pathlib import Path

import pytest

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


def test_a_directory_to_read_says_whether_it_is_missing_or_something_else(tmp_path):
    from baitball.errors import directory_problem
    (tmp_path / "file").write_text("x")
    (tmp_path / "dangling").symlink_to(tmp_path / "gone")
    assert directory_problem(tmp_path) is None
    assert directory_problem(tmp_path / "gone") == f"{tmp_path / 'gone'}: no such directory"
    assert directory_problem(tmp_path / "file", "a sweep directory") == \
        f"{tmp_path / 'file'}: not a sweep directory"
    assert directory_problem(tmp_path / "dangling") == f"{tmp_path / 'dangling'}: not a run directory"


@pytest.mark.parametrize("command", ["view", "animate", "report"])
def test_a_missing_input_directory_is_one_line_saying_so(tmp_path, command, capsys):
    from baitball import cli
    assert cli.main([command, str(tmp_path / "gone")]) == 2
    err = capsys.readouterr().err
    assert err == f"baitball {command}: error: {tmp_path / 'gone'}: no such directory\n"
