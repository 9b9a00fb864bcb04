"""Configuration: presets, files, overrides, validation messages."""

import pytest
import yaml

from baitball.config import ConfigError, dump_yaml, load_config, preset_names, validate


def test_paper_preset_is_the_papers_scenario():
    cfg = load_config("paper")
    assert "paper" in preset_names()
    assert (cfg.prey.count, cfg.predators.count) == (16, 6)
    assert cfg.food.position == (6.0, 6.0)
    assert cfg.sim.mode == "unicycle" and cfg.controller.kind == "jiang-nijmeijer"
    assert cfg.prey.start.center[0] < 0 and cfg.prey.start.center[1] < 0        # 3rd quadrant
    assert cfg.predators.start.center[0] > 0 and cfg.predators.start.center[1] < 0  # 4th


def test_required_key_names_exist():
    cfg = load_config("paper", overrides=["prey.count=3", "predators.count=2", "sim.dt=0.05",
                                          "sim.t_max=10", "sim.mode=point-mass",
                                          "controller.kind=paper", "prey.lambda=0.7"])
    assert (cfg.prey.count, cfg.predators.count, cfg.sim.dt, cfg.sim.t_max) == (3, 2, 0.05, 10)
    assert cfg.sim.mode == "point-mass" and cfg.controller.kind == "paper"
    assert cfg.prey.lambda_ == 0.7


def test_resolved_yaml_round_trips():
    cfg = load_config("paper", overrides=["controller.kanayama.kx=3", "prey.weights=uniform"])
    assert validate(yaml.safe_load(dump_yaml(cfg))) == cfg


def test_files_yaml_and_toml_merge_over_the_preset(tmp_path):
    y = tmp_path / "c.yaml"
    y.write_text("prey:\n  count: 5\nsim:\n  mode: point-mass\n")
    t = tmp_path / "c.toml"
    t.write_text('[prey]\ncount = 7\n[predators.start]\ncenter = [1.0, 2.0]\n')
    assert load_config("paper", y).prey.count == 5
    cfg = load_config("paper", t, ["prey.count=9"])
    assert cfg.prey.count == 9 and cfg.predators.start.center == (1.0, 2.0)
    assert cfg.predators.start.spacing == 2.0   # the rest of the section is kept


@pytest.mark.parametrize("override, field", [
    ("prey.count=-1", "prey.count"),
    ("prey.r_d=.nan", "prey.r_d"),
    ("predators.r2=inf", "predators.r2"),
    ("prey.bogus=1", "prey.bogus"),
    ("nosuch.key=1", "nosuch"),
    ("sim.mode=warp", "sim.mode"),
    ("controller.kind=pid", "controller.kind"),
    ("predators.r2=0.2", "predators.r2"),
    ("sim.dt=0", "sim.dt"),
    ("prey.count=two", "prey.count"),
])
def test_invalid_values_name_the_field(override, field):
    with pytest.raises(ConfigError) as exc:
        load_config("paper", overrides=[override])
    msg = str(exc.value)
    assert field in msg and "\n" not in msg


@pytest.mark.parametrize("text, needle", [
    ("prey: [1, 2", "malformed YAML"),
    ("", "empty"),
    ("- 1\n- 2\n", "mapping"),
    ("!!python/object/apply:os.system ['true']", "malformed YAML"),
])
def test_bad_files(tmp_path, text, needle):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=needle):
        load_config("paper", f)


def test_missing_file_directory_and_bad_override():
    with pytest.raises(ConfigError, match="no such file"):
        load_config("paper", "does-not-exist.yaml")
    with pytest.raises(ConfigError, match="directory"):
        load_config("paper", ".")
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        load_config("paper", overrides=["prey.count"])
    with pytest.raises(ConfigError, match="unknown preset"):
        load_config("nope")


def test_nest_and_merge():
    from baitball.config import merge, nest

    assert nest("prey.start.center", [1, 2]) == {"prey": {"start": {"center": [1, 2]}}}
    assert nest(["prey", "count"], 4) == nest("prey.count", 4) == {"prey": {"count": 4}}
    base = {"prey": {"count": 3, "lambda": 0.5}, "sim": {"dt": 0.1}}
    assert merge(base, nest("prey.count", 4)) == {"prey": {"count": 4, "lambda": 0.5},
                                                  "sim": {"dt": 0.1}}
    assert base["prey"]["count"] == 3                      # the base is not changed
    for bad in ("prey..count", ".count", "", []):
        with pytest.raises(ConfigError, match="empty key"):
            nest(bad, 1)
