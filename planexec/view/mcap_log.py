"""``planexec run ... --mcap FILE`` and ``planexec export TRACE --mcap FILE``: the run as
an MCAP log that Foxglove (and Rerun, which reads MCAP) shows on a timeline.

Messages are JSON with JSON-Schema schemas named after Foxglove's well-known schemas,
which Foxglove reads as such. Topics:

- ``/scene/believed`` (foxglove.SceneUpdate): cubes as the world model has them, the
  hand where the arm says it is; ``/scene/truth``: the simulator's cubes and hand and
  the goal's target (truth records only, simulated runs).
- ``/camera/image`` (foxglove.CompressedImage, PNG): each camera frame the robot read;
  ``/camera/annotations`` (foxglove.ImageAnnotations): windows read, predicted and
  found features on it.
- ``/log`` (foxglove.Log): every step, failure, decision, world-model change and fault.
- ``/planexec/trace`` (planexec.TraceRecord): every trace record as it is;
  ``/planexec/world`` (planexec.WorldModel): the whole world model after each change.

Log and publish times are the record's simulated time (ns). The ``mcap`` library is the
optional extra ``planexec[viz]``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from planexec.errors import MissingComponentError
from planexec.units import INCH
from planexec.view.files import atomic_output
from planexec.view.state import image_points

log = logging.getLogger(__name__)

LOG_KINDS = ("run_start", "step_start", "step_end", "failure", "decision", "recover",
             "world", "fault", "guard", "run_end")
"""Records that become ``/log`` messages."""
FEATURE_KINDS = ("feature", "find_hand", "measurement")

# --------------------------------------------------------------------- schemas


def _obj(title: str, props: dict[str, Any], required: tuple[str, ...] = ()) -> dict[str, Any]:
    out: dict[str, Any] = {"title": title, "type": "object", "properties": props}
    if required:
        out["required"] = list(required)
    return out


def _nums(title: str, names: str) -> dict[str, Any]:
    return _obj(title, {n: {"type": "number"} for n in names}, tuple(names))


TIME = _obj("time", {"sec": {"type": "integer", "minimum": 0},
                     "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}})
COLOR = _nums("foxglove.Color", "rgba")
POINT2 = _nums("foxglove.Point2", "xy")
VECTOR3 = _nums("foxglove.Vector3", "xyz")
POSE = _obj("foxglove.Pose", {"position": VECTOR3,
                              "orientation": _nums("foxglove.Quaternion", "xyzw")},
            ("position", "orientation"))
KEY_VALUE = _obj("foxglove.KeyValuePair", {"key": {"type": "string"},
                                           "value": {"type": "string"}})


def _array(item: dict[str, Any]) -> dict[str, Any]:
    return {"type": "array", "items": item}


def _enum(title: str, names: tuple[str, ...]) -> dict[str, Any]:
    return {"title": title, "oneOf": [{"title": n, "const": i} for i, n in enumerate(names)]}


CUBE = _obj("foxglove.CubePrimitive", {"pose": POSE, "size": VECTOR3, "color": COLOR},
            ("pose", "size", "color"))
TEXT = _obj("foxglove.TextPrimitive", {
    "pose": POSE, "billboard": {"type": "boolean"}, "font_size": {"type": "number"},
    "scale_invariant": {"type": "boolean"}, "color": COLOR, "text": {"type": "string"}},
    ("pose", "billboard", "font_size", "scale_invariant", "color", "text"))
SPHERE = _obj("foxglove.SpherePrimitive", {"pose": POSE, "size": VECTOR3, "color": COLOR},
              ("pose", "size", "color"))
ENTITY = _obj("foxglove.SceneEntity", {
    "timestamp": TIME, "frame_id": {"type": "string"}, "id": {"type": "string"},
    "lifetime": _obj("duration", {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}),
    "frame_locked": {"type": "boolean"}, "metadata": _array(KEY_VALUE),
    "cubes": _array(CUBE), "spheres": _array(SPHERE), "texts": _array(TEXT)},
    ("timestamp", "frame_id", "id", "lifetime", "frame_locked"))
DELETION = _obj("foxglove.SceneEntityDeletion", {
    "timestamp": TIME, "type": _enum("foxglove.SceneEntityDeletionType", ("MATCHING_ID", "ALL")),
    "id": {"type": "string"}}, ("timestamp", "type", "id"))
SCENE_UPDATE = _obj("foxglove.SceneUpdate", {"deletions": _array(DELETION),
                                             "entities": _array(ENTITY)})
COMPRESSED_IMAGE = _obj("foxglove.CompressedImage", {
    "timestamp": TIME, "frame_id": {"type": "string"},
    "data": {"type": "string", "contentEncoding": "base64"}, "format": {"type": "string"}},
    ("timestamp", "frame_id", "data", "format"))
CIRCLE = _obj("foxglove.CircleAnnotation", {
    "timestamp": TIME, "position": POINT2, "diameter": {"type": "number"},
    "thickness": {"type": "number"}, "fill_color": COLOR, "outline_color": COLOR},
    ("timestamp", "position", "diameter", "thickness", "fill_color", "outline_color"))
POINTS = _obj("foxglove.PointsAnnotation", {
    "timestamp": TIME, "type": _enum("foxglove.PointsAnnotationType",
                                     ("UNKNOWN", "POINTS", "LINE_LOOP", "LINE_STRIP",
                                      "LINE_LIST")),
    "points": _array(POINT2), "outline_color": COLOR, "outline_colors": _array(COLOR),
    "fill_color": COLOR, "thickness": {"type": "number"}},
    ("timestamp", "type", "points", "outline_color", "outline_colors", "fill_color",
     "thickness"))
TEXT_ANNOTATION = _obj("foxglove.TextAnnotation", {
    "timestamp": TIME, "position": POINT2, "text": {"type": "string"},
    "font_size": {"type": "number"}, "text_color": COLOR, "background_color": COLOR},
    ("timestamp", "position", "text", "font_size", "text_color", "background_color"))
IMAGE_ANNOTATIONS = _obj("foxglove.ImageAnnotations", {
    "circles": _array(CIRCLE), "points": _array(POINTS), "texts": _array(TEXT_ANNOTATION)})
LOG = _obj("foxglove.Log", {
    "timestamp": TIME, "level": _enum("foxglove.LogLevel", ("UNKNOWN", "DEBUG", "INFO",
                                                            "WARNING", "ERROR", "FATAL")),
    "message": {"type": "string"}, "name": {"type": "string"}, "file": {"type": "string"},
    "line": {"type": "integer", "minimum": 0}},
    ("timestamp", "level", "message", "name", "file", "line"))
TRACE_RECORD = {"title": "planexec.TraceRecord", "type": "object",
                "properties": {"seq": {"type": "integer"}, "t": {"type": "number"},
                               "kind": {"type": "string"}},
                "required": ["seq", "t", "kind"]}
WORLD_MODEL = {"title": "planexec.WorldModel", "type": "object",
               "properties": {"held": {"type": ["string", "null"]},
                              "squares": {"type": "object"}, "objects": {"type": "object"}}}

TOPICS: dict[str, dict[str, Any]] = {
    "/scene/believed": SCENE_UPDATE, "/scene/truth": SCENE_UPDATE,
    "/camera/image": COMPRESSED_IMAGE, "/camera/annotations": IMAGE_ANNOTATIONS,
    "/log": LOG, "/planexec/trace": TRACE_RECORD, "/planexec/world": WORLD_MODEL}
"""Topic -> the JSON schema of its messages (the schema's name is its ``title``)."""

# -------------------------------------------------------------------- messages


def _time(t: float) -> dict[str, int]:
    ns = max(0, round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _rgba(hexa: str, a: float = 1.0) -> dict[str, float]:
    return {"r": int(hexa[1:3], 16) / 255, "g": int(hexa[3:5], 16) / 255,
            "b": int(hexa[5:7], 16) / 255, "a": a}


def _yaw_pose(x: float, y: float, z: float, yaw: float) -> dict[str, Any]:
    import math

    return {"position": {"x": x, "y": y, "z": z},
            "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}}


def _entity(t: float, ident: str, **prims: Any) -> dict[str, Any]:
    return {"timestamp": _time(t), "frame_id": "table", "id": ident,
            "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False, "metadata": [],
            **prims}


def _label(x: float, y: float, z: float, text: str, colour: str) -> dict[str, Any]:
    return {"pose": _yaw_pose(x, y, z, 0.0), "billboard": True, "font_size": 14.0,
            "scale_invariant": True, "color": _rgba(colour), "text": text}


BELIEVED, TRUE, GOAL = "#1565c0", "#8e24aa", "#2e7d32"


def _believed_scene(t: float, state: Any) -> dict[str, Any]:
    entities = []
    for name, (p, s) in state.believed_cubes().items():
        entities.append(_entity(t, f"cube {name}", cubes=[{
            "pose": _yaw_pose(p["x"], p["y"], p["z"], p.get("yaw", 0.0)),
            "size": {"x": s, "y": s, "z": s}, "color": _rgba(BELIEVED, 0.5)}],
            texts=[_label(p["x"], p["y"], p["z"] + s, f"{name} believed", BELIEVED)]))
    hand = state.hand
    if hand is not None:
        entities.append(_entity(t, "hand", spheres=[{
            "pose": _yaw_pose(hand["x"], hand["y"], hand["z"], hand.get("yaw", 0.0)),
            "size": {"x": 0.01, "y": 0.01, "z": 0.01}, "color": _rgba(BELIEVED)}]))
    return {"deletions": [{"timestamp": _time(t), "type": 1, "id": ""}], "entities": entities}


def _true_scene(r: dict[str, Any], sizes: dict[str, float]) -> dict[str, Any]:
    t = float(r["t"])
    entities = []
    for name, c in sorted(r["cubes"].items()):
        s = float(sizes.get(name, 1.25 * INCH))
        entities.append(_entity(t, f"cube {name}", cubes=[{
            "pose": _yaw_pose(c[0], c[1], c[2], c[3]), "size": {"x": s, "y": s, "z": s},
            "color": _rgba(TRUE, 0.35)}],
            texts=[_label(c[0], c[1], c[2] + s, f"{name} true", TRUE)]))
    h = r["hand"]
    entities.append(_entity(t, "hand", spheres=[{
        "pose": _yaw_pose(h[0], h[1], h[2], h[3]), "size": {"x": 0.01, "y": 0.01, "z": 0.01},
        "color": _rgba(TRUE)}]))
    if r.get("target"):
        x, y = r["target"]
        entities.append(_entity(t, "goal", cubes=[{
            "pose": _yaw_pose(x, y, 0.0005, 0.0), "size": {"x": 0.005, "y": 0.005, "z": 0.001},
            "color": _rgba(GOAL)}], texts=[_label(x, y, 0.01, "goal target", GOAL)]))
    return {"deletions": [{"timestamp": _time(t), "type": 1, "id": ""}], "entities": entities}


def _annotations(t: float, views: list[dict[str, Any]]) -> dict[str, Any]:
    """Windows and features on the current frame; image points get +0.5 (Foxglove's
    origin is the top-left pixel's corner, ours its centre)."""
    from planexec.hw.window import Window

    stamp = _time(t)
    circles: list[dict[str, Any]] = []
    polys: list[dict[str, Any]] = []
    texts: list[dict[str, Any]] = []

    def circle(x: float, y: float, d: float, colour: str) -> None:
        circles.append({"timestamp": stamp, "position": {"x": x + 0.5, "y": y + 0.5},
                        "diameter": d, "thickness": 1.0, "fill_color": _rgba(colour, 0.0),
                        "outline_color": _rgba(colour)})

    def poly(kind: int, pts: list[tuple[float, float]], colour: str) -> None:
        polys.append({"timestamp": stamp, "type": kind,
                      "points": [{"x": x + 0.5, "y": y + 0.5} for x, y in pts],
                      "outline_color": _rgba(colour), "outline_colors": [],
                      "fill_color": _rgba(colour, 0.0), "thickness": 1.0})

    for v in views:
        if v["kind"] == "window":
            a = v["window"]
            w = Window(float(a["x"]), float(a["y"]), int(a["width"]), int(a["height"]))
            x0, y0 = w.lside - 0.5, w.fline - 0.5
            x1, y1 = x0 + w.width, y0 + w.height
            poly(2, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)], "#ffb300")
            texts.append({"timestamp": stamp, "position": {"x": x0 + 0.5, "y": y0},
                          "text": f"#{v['n']}", "font_size": 8.0,
                          "text_color": _rgba("#ffb300"), "background_color": _rgba("#000000",
                                                                                    0.0)})
            continue
        r = v["record"]
        pred = image_points(r.get("predicted"))
        if pred:
            poly(1, pred, "#00e5ff")
        found = r.get("found")
        if isinstance(found, dict) and "vertex" in found:
            vx, vy = (float(c) for c in found["vertex"])
            circle(vx, vy, 5.0, "#ff1744")
            for side in found.get("sides") or []:
                poly(3, [(vx, vy), (vx + 12 * side[0], vy + 12 * side[1])], "#00e676")
        elif r.get("kind") == "find_hand":
            for x, y in image_points(r.get("right")) + image_points(r.get("left")):
                circle(x, y, 5.0, "#ff1744")
        elif found:
            for x, y in image_points(found):
                circle(x, y, 5.0, "#ff1744")
        else:
            for x, y in pred:
                circle(x, y, 10.0, "#ff00ff")
    return {"circles": circles, "points": polys, "texts": texts}


LEVELS = {"failure": 4, "decision": 3, "fault": 3, "run_end": 2}


def _log_message(r: dict[str, Any]) -> dict[str, Any]:
    kind = r["kind"]
    where = r.get("src") or (r.get("route") or {}).get("source") or r.get("source") or ""
    file, line = _file_line(where)
    if kind == "step_start":
        what = r.get("skill") or (f"plan {r['plan']}" if r.get("plan") else "loop")
        text = f"start {r['step']} [{what}] attempt {r.get('attempt')} args {r.get('args')}"
    elif kind == "step_end":
        text = f"end {r['step']}: {r.get('outcome')}" + (
            f" result {r['result']}" if "result" in r else "")
    elif kind == "failure":
        f = r.get("failure") or {}
        text = f"failure at {r['step']} ({r.get('phase')}): {f.get('code')}: {f.get('message')}"
    elif kind == "decision":
        text = f"decision for {r['step']}: {r.get('action')}: {r.get('reason')}"
    elif kind == "world":
        text = f"world model ({r['step']}, {r.get('phase')}): " + "; ".join(
            f"{d['field']} {d['old']!r} -> {d['new']!r}" for op in r.get("ops", [])
            for d in op.get("diff", []))
    elif kind == "fault":
        text = f"fault {r.get('fault')} {r.get('event')} on {r.get('command')}"
    elif kind == "guard":
        text = (f"guard {r['step']}: rules {r.get('rules')} hold" if r.get("ok")
                else f"guard {r['step']}: rule {r.get('rule')} violated")
    elif kind == "recover":
        text = f"recovery plan {r.get('plan')} for {r['step']}"
    elif kind == "run_start":
        text = f"run of {r.get('plan')} (seed {r.get('seed')})"
    else:
        text = f"run {r.get('status')} after {r.get('steps')} skill calls"
    level = LEVELS.get(kind, 2)
    if kind == "step_end" and r.get("outcome") == "failed":
        level = 3
    return {"timestamp": _time(float(r["t"])), "level": level, "message": text,
            "name": r.get("step") or "planexec", "file": file, "line": line}


def _file_line(where: str) -> tuple[str, int]:
    parts = str(where).rsplit(":", 2)
    if len(parts) == 3 and parts[1].isdigit():
        return parts[0], int(parts[1])
    return str(where), 0


# ---------------------------------------------------------------------- writer


def _writer_module() -> Any:
    try:
        from mcap import writer
    except ImportError:
        raise MissingComponentError(
            "MCAP needs the mcap library: pip install 'planexec[viz]'") from None
    return writer


def messages(records: Iterable[dict[str, Any]]) -> Iterable[tuple[str, float, dict[str, Any]]]:
    """(topic, simulated time, message) for every message the log gets, in order."""
    from planexec.view.replay import _finite
    from planexec.view.state import RunState

    state = RunState()
    views: list[dict[str, Any]] = []
    reads = 0
    for r in records:
        r = _finite(r)
        kind, t = r.get("kind"), float(r.get("t", 0.0))
        yield "/planexec/trace", t, r
        if kind in LOG_KINDS:
            yield "/log", t, _log_message(r)
        changed = state.feed(r)
        if changed == "world" and state.world is not None:
            yield "/planexec/world", t, state.world
        if state.world is not None and changed in ("world", "hand"):
            yield "/scene/believed", t, _believed_scene(t, state)
        elif changed == "truth":
            yield "/scene/truth", t, _true_scene(r, state.sizes)
        if kind == "frame":
            views = []
            yield "/camera/image", t, {"timestamp": _time(t), "frame_id": "camera",
                                       "data": r["png"], "format": "png"}
        elif (kind == "hardware" and r.get("part") == "camera"
              and r.get("command") == "read_window"):
            reads += 1
            args = r.get("args") or []
            if args and isinstance(args[0], dict) and "x" in args[0]:
                views.append({"kind": "window", "window": args[0], "n": reads})
                yield "/camera/annotations", t, _annotations(t, views)
        elif kind in FEATURE_KINDS:
            views.append({"kind": "feature", "record": r})
            yield "/camera/annotations", t, _annotations(t, views)


def write_mcap(path: str | Path, records: Iterable[dict[str, Any]]) -> dict[str, int]:
    """Write ``records`` as an MCAP file at ``path`` (through a temporary file and a
    rename); returns messages written per topic."""
    writer_mod = _writer_module()
    counts = dict.fromkeys(TOPICS, 0)
    with atomic_output(path, "wb") as stream:
        w = writer_mod.Writer(stream)
        w.start(profile="", library="planexec")
        channels = {}
        for topic, schema in TOPICS.items():
            sid = w.register_schema(name=schema["title"], encoding="jsonschema",
                                    data=json.dumps(schema).encode())
            channels[topic] = w.register_channel(topic=topic, message_encoding="json",
                                                 schema_id=sid)
        for seq, (topic, t, msg) in enumerate(messages(records)):
            ns = max(0, round(t * 1e9))
            w.add_message(channel_id=channels[topic], log_time=ns, publish_time=ns,
                          sequence=seq, data=json.dumps(msg, separators=(",", ":"),
                                                        ensure_ascii=False).encode())
            counts[topic] += 1
        w.finish()
    log.info("MCAP written to %s: %s", path, counts)
    return counts


def export_trace(trace: str | Path, out: str | Path) -> dict[str, int]:
    """``planexec export TRACE --mcap FILE``."""
    from planexec.exec.trace import read_trace

    _writer_module()  # a missing extra is said before the trace is read
    return write_mcap(out, read_trace(trace))


__all__ = ["TOPICS", "export_trace", "messages", "write_mcap"]
