"""How ``baitball bench`` finds its peers' simple_tag: the version picked among a
package's names, "not installed" told apart from "installed without simple_tag", on
stand-in packages and on the installed MPE2 and VMAS."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from baitball import bench
from baitball.bench import PeerScenarioMissing, harness, peers, pick_version

# --- the name picking -------------------------------------------------------------------


@pytest.mark.parametrize("names, want", [
    (["simple_tag_v3"], "simple_tag_v3"),
    (["simple_tag_v3", "simple_tag_v4"], "simple_tag_v4"),
    (["simple_tag_v4", "simple_tag_v3"], "simple_tag_v4"),            # order does not matter
    (["simple_tag_v9", "simple_tag_v10", "simple_tag_v2"], "simple_tag_v10"),  # numbers
    (["simple_v3", "simple_spread_v4", "simple_tag_v3", "simple_world_comm_v9"],
     "simple_tag_v3"),                                                # other scenarios
    (["simple_tag", "simple_tag_v1"], "simple_tag_v1"),               # a version beats none
    (["simple_tag", "simple_spread"], "simple_tag"),                  # VMAS's plain names
])
def test_the_highest_version_wins(names, want):
    assert pick_version(names, "simple_tag", "pkg 1.0") == want


@pytest.mark.parametrize("names", [
    [], ["simple_v3", "simple_spread_v4"], ["simple_tag_v", "simple_tag_vx", "simple_tag_v4a",
                                            "my_simple_tag_v9", "simple_tag_v4.py"],
])
def test_no_simple_tag_is_a_clear_error(names):
    with pytest.raises(PeerScenarioMissing) as info:
        pick_version(names + ["_private"], "simple_tag", "mpe2 9.9.0")
    msg = str(info.value)
    assert msg.startswith("mpe2 9.9.0 is installed but ships no simple_tag")
    assert "simple_tag_v<N>" in msg and "_private" not in msg
    for name in names:
        assert name in msg
    assert not isinstance(info.value, ImportError)  # never read as "not installed"


# --- finding the package, on stand-ins --------------------------------------------------

def _package(root, name, modules):
    """A package ``name`` (dotted: its parents too) under ``root`` with ``modules``, each
    defining ``env`` and ``parallel_env`` that return the module's name."""
    d = root
    for part in name.split("."):
        d = d / part
        d.mkdir(exist_ok=True)
        (d / "__init__.py").touch()
    for m in modules:
        (d / f"{m}.py").write_text(f"def env(**kw):\n    return {m!r}\n\n"
                                   f"def parallel_env(**kw):\n    return {m!r}\n")


@pytest.fixture
def homes(tmp_path, monkeypatch):
    """Two stand-in homes of MPE, tried in order, neither installed yet."""
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(peers, "MPE_HOMES", ("bbfake_mpe2", "bbfake_pz.mpe"))
    yield tmp_path
    for name in [m for m in sys.modules if m.startswith("bbfake_")]:
        del sys.modules[name]  # else find_spec would return the imported one's folder


def test_not_installed(homes):
    with pytest.raises(ModuleNotFoundError) as info:
        bench.simple_tag_source()
    assert info.value.name == "mpe2" and "not installed" in str(info.value)
    assert bench.peers_available()["mpe2"] is False


def test_a_stub_without_modules_is_not_installed(homes):
    _package(homes, "bbfake_pz.mpe", [])            # PettingZoo >= 1.25 keeps such a stub
    with pytest.raises(ModuleNotFoundError):
        bench.simple_tag_source()


def test_installed_without_simple_tag(homes):
    _package(homes, "bbfake_mpe2", ["simple_v3", "simple_spread_v4"])
    with pytest.raises(PeerScenarioMissing, match="bbfake_mpe2 .* is installed but ships no "
                       "simple_tag .*simple_spread_v4, simple_v3"):
        bench.simple_tag_source()
    assert bench.peers_available()["mpe2"] is True  # installed: its cases report the error
    with pytest.raises(PeerScenarioMissing):
        bench.peer_source("mpe2")


def test_the_newest_module_is_imported(homes):
    _package(homes, "bbfake_mpe2", ["simple_tag_v3", "simple_tag_v12", "simple_tag_v7"])
    module, where = bench.simple_tag_source()
    assert module == "bbfake_mpe2.simple_tag_v12" and where.startswith("bbfake_mpe2 ")
    assert bench.simple_tag().parallel_env() == "simple_tag_v12"
    assert bench.peer_source("mpe2").endswith(", bbfake_mpe2.simple_tag_v12")


def test_an_older_home_serves_when_the_first_lacks_it(homes):
    _package(homes, "bbfake_mpe2", ["simple_v3"])
    _package(homes, "bbfake_pz.mpe", ["simple_tag_v2", "simple_tag_v3"])
    assert bench.simple_tag_source()[0] == "bbfake_pz.mpe.simple_tag_v3"


def test_vmas_scenarios_are_read_from_its_folder(tmp_path, monkeypatch):
    root = tmp_path / "scenarios"
    (root / "mpe").mkdir(parents=True)
    for f in ("__init__.py", "flocking.py", "mpe/simple_spread.py"):
        (root / f).touch()
    monkeypatch.setattr(peers, "_package_dirs",
                        lambda name: [str(root if name.endswith("scenarios") else tmp_path)])
    with pytest.raises(PeerScenarioMissing, match="vmas .* ships no simple_tag"):
        bench.vmas_simple_tag()
    (root / "mpe" / "simple_tag.py").touch()
    assert bench.vmas_simple_tag() == "simple_tag"
    monkeypatch.setattr(peers, "_package_dirs", lambda name: [])
    with pytest.raises(ModuleNotFoundError, match="VMAS is not installed"):
        bench.vmas_simple_tag()


def test_an_installed_peer_without_simple_tag_is_an_error_row(monkeypatch):
    spec = dict(case="peer", peer="mpe2", api="parallel", batch=1, steps=3, repeats=1)

    def missing(peer):
        raise PeerScenarioMissing("mpe2 9.9.0 is installed but ships no simple_tag")

    def no_process(spec, timeout=0):
        raise AssertionError("no case to run")

    monkeypatch.setattr(harness, "plan", lambda *a: [spec])
    monkeypatch.setattr(harness, "peers_available", lambda: {"vmas": False, "mpe2": True})
    monkeypatch.setattr(harness, "peer_source", missing)
    monkeypatch.setattr(harness, "run_isolated", no_process)
    lines = []
    rows = bench.run(quick=True, echo=lines.append)
    assert rows[0]["error"] == "mpe2 9.9.0 is installed but ships no simple_tag"
    assert "peer mpe2: mpe2 9.9.0 is installed but ships no simple_tag" in lines
    assert not any("not installed" in line for line in lines)


# --- the installed peers ----------------------------------------------------------------

def test_the_installed_mpe2_simple_tag_is_built_and_stepped():
    import pkgutil

    import mpe2
    module, where = bench.simple_tag_source()
    shipped = [m.name for m in pkgutil.iter_modules(mpe2.__path__)
               if re.fullmatch(r"simple_tag_v\d+", m.name)]
    assert module == "mpe2." + max(shipped, key=lambda n: int(n.rsplit("v", 1)[1]))
    assert where.startswith("mpe2 ")
    env = bench.simple_tag().parallel_env(num_good=2, num_adversaries=3, num_obstacles=0,
                                          max_cycles=5, continuous_actions=True)
    obs, _ = env.reset(seed=0)
    assert len(env.agents) == 5 and set(obs) == set(env.agents)
    rng = np.random.default_rng(0)
    for _ in range(5):
        actions = {a: rng.uniform(0, 1, env.action_space(a).shape).astype(np.float32)
                   for a in env.agents}
        obs, rewards, _, _, _ = env.step(actions)
        assert set(rewards) == set(actions)
        assert all(np.isfinite(o).all() for o in obs.values())
    assert not env.agents                            # truncated at max_cycles


def test_the_installed_vmas_has_simple_tag():
    assert importlib.util.find_spec("vmas") is not None  # not imported: it imports torch
    assert bench.vmas_simple_tag() == "simple_tag"
    assert bench.peer_source("vmas").startswith("vmas ")


def test_the_mpe2_peer_case_runs():
    row = bench.run_case(dict(case="peer", peer="mpe2", api="aec", batch=1, steps=3,
                              repeats=1, ours_steps=3, min_s=0.0))
    assert row["peer"] == "MPE2 simple_tag (aec)" and row["agent_steps_per_s"] > 0
    assert re.fullmatch(r"mpe2 \S+, mpe2\.simple_tag_v\d+", row["peer_source"])
    assert row["peer_source"] in bench.format_row(row)


# --- the harness's place ----------------------------------------------------------------

SRC = Path(bench.__file__).parents[1]   # src/baitball


def _imports(path):
    """The modules ``path`` imports, relative imports resolved against its package."""
    import ast
    src = Path(path)
    package = ["baitball", *src.relative_to(SRC).with_suffix("").parts[:-1]]
    out = set()
    for node in ast.walk(ast.parse(src.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
    return out


def test_only_the_bench_command_imports_the_harness():
    users = sorted(str(p.relative_to(SRC)) for p in SRC.rglob("*.py")
                   if "bench" not in p.relative_to(SRC).parts
                   and any(m == "baitball.bench" or m.startswith("baitball.bench.")
                           for m in _imports(p)))
    assert users == ["commands/bench.py"]
    assert _imports(SRC / "engine" / "entries.py")      # the scan sees imports at all
    assert "baitball.bench" in _imports(SRC / "commands" / "bench.py")


def test_no_function_of_the_harness_is_long():
    import ast
    long = [(p.name, n.name, n.end_lineno - n.lineno + 1)
            for p in (SRC / "bench").glob("*.py")
            for n in ast.walk(ast.parse(p.read_text()))
            if isinstance(n, ast.FunctionDef) and n.end_lineno - n.lineno + 1 > 80]
    assert not long
