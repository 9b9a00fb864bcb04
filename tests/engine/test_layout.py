"""The state's layout, declared once (engine/layout.py): what is made from it agrees."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baitball.config import load_config
from baitball.engine import init, layout
from baitball.engine.state import State

DOCS = Path(__file__).parents[2] / "docs" / "architecture.md"


def test_every_field_is_in_one_group_and_the_state_has_exactly_the_fields():
    grouped = [k for names in layout.GROUP_FIELDS.values() for k in names]
    assert sorted(grouped) == sorted(layout.NAMES) and len(set(grouped)) == len(grouped)
    _, st = init(load_config("paper"), [0, 1])
    assert list(st.arrays()) == list(layout.NAMES)
    g = layout.groups(st)
    for group, names in layout.GROUP_FIELDS.items():
        for k in names:
            assert getattr(getattr(g, group), k) is getattr(st, k)


def test_init_gives_each_field_its_declared_dtype_and_shape():
    _, st = init(load_config("paper"), [0, 1, 2], backend="fast")
    N, P = 16, 6
    size = layout.sizes(3, N, P, 1, N * P, layout.held_room(N, P))
    for f in layout.FIELDS:
        a = getattr(st, f.name)
        assert a.dtype == f.dtype and a.shape == layout.shape(f, size), f.name


def test_the_decided_and_advanced_fields_cover_the_state_but_home():
    assert set(layout.DECIDED) | set(layout.ADVANCED) | {"home"} == set(layout.NAMES)
    assert not set(layout.DECIDED) & set(layout.ADVANCED)


def test_a_state_refuses_a_missing_or_unknown_field():
    _, st = init(load_config("paper"), [0])
    arrays = st.arrays()
    arrays.pop("pos")
    try:
        State(n_prey=16, **arrays, extra=np.zeros(1))
    except TypeError as exc:
        assert "pos" in str(exc) and "extra" in str(exc)
    else:
        raise AssertionError("State took a wrong set of fields")


def test_the_docs_hold_the_layouts_table():
    text = DOCS.read_text()
    start = text.index("<!-- layout table -->\n") + len("<!-- layout table -->\n")
    assert text[start:text.index("<!-- /layout table -->")] == layout.table()


def test_the_recorded_keys_are_the_fields_in_the_trajectory_schema():
    # each key the recorder writes a frame of comes from one field, its shape the
    # field's with the vehicles cut to the prey or the predators and T for B
    from baitball.schema import TRAJECTORY
    fields = {f.name: f for f in layout.FIELDS}
    assert layout.RECORDED and set(layout.RECORDED) <= set(TRAJECTORY)
    for key, (name, side) in layout.RECORDED.items():
        shape = fields[name].shape
        cut = {"prey": "N", "pred": "P", None: None}[side]
        want = tuple("T" if s == "B" else cut if s == "M" else s for s in shape)
        assert TRAJECTORY[key][0] == want, key
        assert key.startswith({"prey": "prey_", "pred": "pred_"}.get(side, ""))
