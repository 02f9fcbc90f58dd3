"""The envelope's scene families (scenes/families/, docs/envelope.md): the generator's
constraints hold in every draw, and the defaults draw what they drew before."""

from __future__ import annotations

import math

import pytest

from planexec.errors import SceneError
from planexec.families import (
    RASTER_ANGLE,
    _extent,
    _gap,
    _lens,
    _overlap,
    _square_of,
    _xy,
    family_from_data,
    load_family,
)
from planexec.units import INCH
from planexec.yamlio import load_yaml

SEEDS = range(30)


def _objects(scene):
    return {o["name"]: o for o in scene["objects"]}


def test_default_family_draws_what_it_drew_before():
    # the bench's scenes (seeds 1000-1199 of bench/tasks.py) must not move
    a = _objects(load_family("default").draw(3).scene)["A"]
    assert a["position"] == pytest.approx([-0.08419608923641553, -0.020725065662295337])


def test_placement_is_within_range_of_the_lens_and_seen_whole():
    fam = load_family("placement")
    far = 0
    for seed in SEEDS:
        scene = fam.draw(seed).scene
        lens = _lens(scene)
        objs = list(scene["objects"])
        for o in objs:
            x, y = _xy(o)
            d = math.dist(lens, (x, y, o_size(o) / 2))
            assert 20 * INCH <= d <= 40 * INCH
            far = max(far, d)
        ea, eb = (_extent(lens, *_xy(o), o["yaw"], o_size(o), 0.0) for o in objs)
        assert not _overlap(ea, eb), f"seed {seed}: one cube hides the other"
    assert far > 33 * INCH  # the range is used, not only the middle of the table


def o_size(o):
    from planexec.units import parse_quantity

    return float(parse_quantity(o["size"], "length"))


def test_some_cubes_show_a_face_exactly_edge_on():
    fam = load_family("placement")
    edge_on = 0
    for seed in SEEDS:
        scene = fam.draw(seed).scene
        lens = _lens(scene)
        for o in scene["objects"]:
            x, y = _xy(o)
            assert -math.pi / 4 <= o["yaw"] < math.pi / 4
            sight = math.atan2(y - lens[1], x - lens[0])
            # a face normal (yaw + k 90 deg) square to the line of sight
            off = min(abs(math.sin(o["yaw"] + k * math.pi / 2 - sight - math.pi / 2))
                      for k in range(4))
            edge_on += off < 1e-9
    assert 3 <= edge_on <= 25


def test_clutter_lies_near_a_task_cube_and_clear_of_all():
    fam = load_family("clutter")
    counts = set()
    for seed in SEEDS:
        objs = _objects(fam.draw(seed).scene)
        extra = [o for n, o in objs.items() if n not in ("A", "B")]
        counts.add(len(extra))
        for o in extra:
            assert o_size(o) in (pytest.approx(1.25 * INCH), pytest.approx(1.5 * INCH))
            gaps = [_gap(_square_of(o), _square_of(objs[n])) for n in ("A", "B")]
            assert 0.99 * INCH <= min(gaps) <= 3.01 * INCH
            for p in objs.values():
                if p is not o:
                    assert _gap(_square_of(o), _square_of(p)) >= 0.99 * INCH
    assert counts == {1, 2}


def test_errors_family_draws_the_field_shape_and_scale_drift():
    fam = load_family("errors")
    for seed in SEEDS:
        scene = fam.draw(seed).scene
        field = scene["arm"]["error_field"]
        assert 20 * INCH <= field["wavelength"] <= 40 * INCH
        assert 0 <= field["z_max"] <= 0.08 * INCH
        drift = scene["camera"]["drift"]
        assert abs(drift["focus_offset"]) <= 0.01 * INCH
        # the image motion of the offsets and the scales at the starting head: <= 20 units
        head = scene["camera"]["true"]
        pan_pot = (head["pan"] + 2.0) / 0.5e-3
        tilt_pot = (head["tilt"] - 0.1) / 0.4e-3
        offset = math.hypot(drift["pan_pot_offset"], drift["tilt_pot_offset"])
        scale = math.hypot(drift["pan_pot_scale"] * pan_pot, drift["tilt_pot_scale"] * tilt_pot)
        assert (offset + scale) / RASTER_ANGLE <= 20.0 + 1e-6
        assert scale <= offset + 1e-12  # at most half of it in the scales


def test_unstack_family_moves_the_stack_together():
    fam = load_family("unstack")
    for seed in range(5):
        objs = _objects(fam.draw(seed).scene)
        (ax, ay), (bx, by) = _xy(objs["A"]), _xy(objs["B"])
        assert objs["A"]["support"] == "B"
        assert math.hypot(ax - bx, ay - by) < 0.1 * INCH


def test_scale_share_without_drift_is_refused_at_its_line(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("family: bad\nbase: default\ncamera:\n  scale_share: [0, 0.5]\n")
    data, marks = load_yaml(f, error_cls=SceneError)
    with pytest.raises(SceneError, match="scale_share is a share of drift") as exc:
        family_from_data(data, marks, tmp_path)
    assert "bad.yaml:4" in str(exc.value) or "bad.yaml:3" in str(exc.value)


def test_a_range_no_draw_can_meet_is_refused():
    data = {"family": "tight", "base": "default",
            "cubes": {"x": ["-1 in", "1 in"], "y": ["-1 in", "1 in"],
                      "camera_range": ["50 in", "60 in"]}}
    from planexec.yamlio import Marks

    with pytest.raises(SceneError, match="cannot put 2 cubes"):
        family_from_data(data, Marks("tight.yaml"), tmp_dir())


def tmp_dir():
    from planexec.bundled import DATA

    return DATA / "scenes" / "families"
