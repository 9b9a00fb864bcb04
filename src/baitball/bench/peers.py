"""Finding the peers ``baitball bench`` measures against (VMAS, MPE2) and their
``simple_tag``, without importing them.

Peers rename their scenarios between releases (MPE2 1.2 made simple_tag_v3 simple_tag_v4),
so the benchmark looks the name up in what the installed release ships instead of fixing it.
"""

from __future__ import annotations

import os
import re

from .cases import PAPER_N, PAPER_P

#: Packages that ship MPE's ``simple_tag_v<N>``, in the order they are tried: MPE2, then
#: PettingZoo before 1.25 (``pettingzoo.mpe``; later releases keep only a stub there that
#: points to MPE2, which lists no module and so does not count).
MPE_HOMES = ("mpe2", "pettingzoo.mpe")


class PeerScenarioMissing(LookupError):
    """A peer's package is installed but ships no scenario of the name the benchmark runs.

    Kept apart from ``ImportError``, which means the package is not installed at all.
    """


def pick_version(names, base: str, where: str) -> str:
    """The newest version of a scenario among a package's names.

    Parameters
    ----------
    names : iterable of str
        Module or scenario names, e.g. ``["simple_tag_v3", "simple_tag_v4", "simple_v3"]``.
    base : str
        The scenario's unversioned name, e.g. ``"simple_tag"``.
    where : str
        The package and its version (``"mpe2 1.2.0"``), for the error message.

    Returns
    -------
    str
        ``base_v<N>`` with the highest ``N`` (compared as numbers: ``v10`` beats ``v9``);
        else ``base`` itself when it is among ``names``.

    Raises
    ------
    PeerScenarioMissing
        When ``names`` holds neither.
    """
    names = sorted(set(names))
    pattern = re.compile(rf"{re.escape(base)}_v(\d+)")
    found = [(int(m.group(1)), name) for name in names if (m := pattern.fullmatch(name))]
    if found:
        return max(found)[1]
    if base in names:
        return base
    listed = ", ".join(n for n in names if not n.startswith("_")) or "nothing"
    raise PeerScenarioMissing(f"{where} is installed but ships no {base} (looked for "
                              f"{base}_v<N> and {base}; it has: {listed})")


def _package_dirs(name: str) -> list[str]:
    """The folders of package ``name`` (dotted names too), found without importing it
    (its parent package is not imported either); ``[]`` when it is not installed."""
    import importlib.util
    top, *rest = name.split(".")
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        return []
    if spec is None or not spec.submodule_search_locations:
        return []
    dirs = [os.path.join(d, *rest) for d in spec.submodule_search_locations]
    return [d for d in dirs if os.path.isdir(d)]


def _distribution_version(package: str) -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version(package)
    except PackageNotFoundError:
        return "(version unknown)"


def _mpe_homes() -> list[tuple[str, str, list[str]]]:
    """``(package, "name version", module names)`` of each installed home of MPE that
    lists modules, in the order of :data:`MPE_HOMES`."""
    import pkgutil
    out = []
    for home in MPE_HOMES:
        dirs = _package_dirs(home)
        names = [m.name for m in pkgutil.iter_modules(dirs)] if dirs else []
        if names:
            top = home.split(".")[0]
            out.append((home, f"{top} {_distribution_version(top)}", names))
    return out


def simple_tag_source() -> tuple[str, str]:
    """Where MPE's ``simple_tag`` comes from, without importing it.

    Returns
    -------
    module : str
        The module of the newest ``simple_tag_v<N>``, e.g. ``"mpe2.simple_tag_v4"``.
    where : str
        The package that ships it and its version, e.g. ``"mpe2 1.2.0"``.

    Raises
    ------
    ModuleNotFoundError
        When no package of :data:`MPE_HOMES` is installed (``name`` is ``"mpe2"``).
    PeerScenarioMissing
        When one is, but none ships a ``simple_tag``.
    """
    missing = None
    for home, where, names in _mpe_homes():
        try:
            return f"{home}.{pick_version(names, 'simple_tag', where)}", where
        except PeerScenarioMissing as exc:
            missing = missing or exc
    if missing is not None:
        raise missing
    raise ModuleNotFoundError("MPE2 is not installed (pip install mpe2)", name="mpe2")


def simple_tag():
    """MPE's ``simple_tag`` module, the newest version the installed MPE2 ships.

    Returns
    -------
    module
        A module with ``env`` and ``parallel_env`` (see :func:`simple_tag_source`).

    Raises
    ------
    ModuleNotFoundError
        When MPE2 is not installed.
    PeerScenarioMissing
        When it is, but ships no ``simple_tag`` (or one without ``env``/``parallel_env``).
    """
    import importlib
    module, where = simple_tag_source()
    mod = importlib.import_module(module)
    if not all(hasattr(mod, f) for f in ("env", "parallel_env")):
        raise PeerScenarioMissing(f"{where}: {module} has no env/parallel_env")
    return mod


def vmas_simple_tag() -> str:
    """The name of VMAS's ``simple_tag`` scenario in the installed VMAS.

    ``vmas.make_env`` loads a scenario by file name from anywhere under its
    ``vmas/scenarios`` folder; this looks there the same way, without importing VMAS.

    Returns
    -------
    str
        ``simple_tag`` (VMAS 1.x), or the newest ``simple_tag_v<N>`` should VMAS version it.

    Raises
    ------
    ModuleNotFoundError
        When VMAS is not installed.
    PeerScenarioMissing
        When it is, but ships no such scenario.
    """
    if not _package_dirs("vmas"):
        raise ModuleNotFoundError("VMAS is not installed (pip install vmas)", name="vmas")
    roots = _package_dirs("vmas.scenarios")
    names = [os.path.splitext(f)[0] for root in roots for _, _, files in os.walk(root)
             for f in files if f.endswith(".py") and not f.startswith("_")]
    return pick_version(names, "simple_tag", f"vmas {_distribution_version('vmas')}")


def check_agents(what: str, n: int) -> None:
    """Refuse a peer env that did not take the agent counts asked for (a renamed keyword
    would leave the scenario's defaults, and the ratios would compare unlike sizes)."""
    if n != PAPER_N + PAPER_P:
        raise RuntimeError(f"{what} built {n} agents, not {PAPER_N} good + {PAPER_P} "
                           "adversaries: its keywords changed")


def peer_source(peer: str) -> str:
    """What a peer case runs, for the printed rows: the package, its version and the
    scenario found in it.

    Parameters
    ----------
    peer : {"vmas", "mpe2"}
        The peer of a ``case="peer"`` spec.

    Returns
    -------
    str
        E.g. ``"vmas 1.5.2, scenario simple_tag"`` or ``"mpe2 1.2.0, mpe2.simple_tag_v4"``.

    Raises
    ------
    ModuleNotFoundError
        When the peer is not installed.
    PeerScenarioMissing
        When it is, but ships no ``simple_tag``.
    """
    if peer == "vmas":
        scenario = vmas_simple_tag()
        return f"vmas {_distribution_version('vmas')}, scenario {scenario}"
    module, where = simple_tag_source()
    return f"{where}, {module}"


def peers_available() -> dict[str, bool]:
    """Which peers are installed (without importing them); an installed one that ships
    no ``simple_tag`` counts, and its case fails with :class:`PeerScenarioMissing`."""
    return {"vmas": bool(_package_dirs("vmas")), "mpe2": bool(_mpe_homes())}
