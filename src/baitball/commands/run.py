"""``baitball run``: one episode, written with its figures."""

from __future__ import annotations

import time

from ..progress import progress_bar
from ..recorder import check_budget, json_bytes, simulate, write_run
from ..errors import UsageError
from ..storage import DirLock
from ._common import (add_budget_arguments, add_config_arguments,
                      check_replaceable, config_from_args, output_dir, seed_type)

NAME = "run"
HELP = ("run one episode and write summary.json, trajectory.npz, config.yaml, frames.png "
        "and figures/")


def add_arguments(p):
    add_config_arguments(p)
    p.add_argument("--seed", type=seed_type, default=0,
                   help="episode seed, any integer >= 0 (default 0)")
    p.add_argument("--out", default="out/run", metavar="DIR",
                   help="output directory, replaced whole when the run is written; an existing "
                   "one must be empty or a run directory baitball wrote (default out/run)")
    p.add_argument("--no-plots", action="store_true",
                   help="write no figure (neither frames.png nor figures/)")
    for team in ("prey", "predator"):
        p.add_argument(f"--{team}-policy", metavar="FILE", help=f"fly the {team} team with a "
                       "learned policy (a policy file or a baitball train directory)")
    add_budget_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def pilot_from_args(cfg, args):
    """The configuration under the decisions of ``--prey-policy`` and
    ``--predator-policy`` (:mod:`baitball.learning.decisions`), their pilot (None
    without them), and what each team flies, for the summary."""
    given = {"prey": args.prey_policy, "predators": args.predator_policy}
    if not any(given.values()):
        return cfg, None, {}
    from ..learning import require_rl
    require_rl()
    from ..learning.evaluate import Chain, pilot_for
    from ..learning.policy import Policy
    policies, flown = [], {}
    for team, path in given.items():
        if path:
            policy = Policy.load(path)
            if not policy.serves(team):
                raise UsageError(f"--{team.rstrip('s')}-policy {path}: a policy of the "
                                 f"{policy.team} team, not the {team}")
            policies.append((team, policy))
            flown[team] = {"policy": str(path), "task": policy.meta.get("task"),
                           "steps": policy.meta.get("steps")}
    for _, policy in policies:
        cfg = policy.configure(cfg)
    pilots = [pilot_for(cfg, policy, [team]) for team, policy in policies]
    return cfg, (pilots[0] if len(pilots) == 1 else Chain(pilots)), flown


def main(args) -> int:
    cfg, pilot, flown = pilot_from_args(config_from_args(args), args)
    check_budget(cfg, 1, True, args.max_steps, args.max_record_mb)
    out = output_dir(args.out)
    with DirLock(out, "run"):
        check_replaceable(out, "run")
        t0 = time.perf_counter()
        with progress_bar("run", quiet=args.quiet) as bar:
            run = simulate(cfg, args.seed, progress=bar, max_steps=args.max_steps,
                           max_record_mb=args.max_record_mb, pilot=pilot)[0]
        if flown:
            run.summary["policies"] = flown
        wall = time.perf_counter() - t0

        def figures(d):
            if not args.no_plots:
                from ..viz.figures import write_figures
                from ..world import obstacles
                with progress_bar("figures", quiet=args.quiet) as bar:
                    write_figures(run.trajectory, run.summary, d / "figures", progress=bar,
                                  obstacles=obstacles(cfg))
                # The eight frames also at the top of the run directory, where they were.
                (d / "frames.png").write_bytes((d / "figures" / "frames.png").read_bytes())
            (d / "timing.json").write_bytes(json_bytes(
                {"wall_s": wall, "steps_per_s": run.summary["steps"] / max(wall, 1e-9)}))

        write_run(run, out, figures)  # the directory whole, or the old one untouched
    s = run.summary
    print(f"{s['end_reason']} at t = {s['t_end']:.1f} s: killed {s['killed']}, escaped "
          f"{s['escaped']}, alive {s['alive']}, attacks {s['attacks']} -> {out}")
    return 0
