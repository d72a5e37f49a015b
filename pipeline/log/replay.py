"""``uavplan replay``: run every recorded stage again from its recorded input and compare.

Outputs must match exactly except floats, which may differ by 1e-9 relative (none do in
practice: every stage is deterministic). No key is skipped: no stage reads a clock.
A truncated log is replayed as far as it is complete, and the report says where it ends.
"""

from __future__ import annotations

import json
import math
import typing
from dataclasses import dataclass

from uavplan.mission.stages import STAGES, StageName
from uavplan.pipeline.log.mcap_log import read_log, stage_messages

FLOAT_RTOL = 1e-9


def difference(a, b) -> float:
    """Largest relative difference between two JSON values; inf when their shape differs.

    Parameters
    ----------
    a, b : object
        JSON values.

    Returns
    -------
    float
        The difference (0 when equal).
    """
    if isinstance(a, dict) and isinstance(b, dict):
        keys = a.keys() | b.keys()
        if any(k not in a or k not in b for k in keys):
            return math.inf
        return max((difference(a[k], b[k]) for k in keys), default=0.0)
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return math.inf
        return max((difference(x, y) for x, y in zip(a, b)), default=0.0)
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or a is None or b is None:
        return 0.0 if a == b else math.inf
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if a == b:
            return 0.0
        return abs(a - b) / max(1.0, abs(b))
    return 0.0 if a == b else math.inf


@dataclass(frozen=True)
class ReplayRow:
    stage: str
    iteration: int
    call: int
    match: bool
    max_difference: float
    note: str = ""


class UnresolvedInput(ValueError):
    """A recorded input refers to a record the log does not hold, or that does not reproduce."""


def _as_recorded(out) -> object:
    """A stage output as the log holds it (through JSON text: tuples become lists)."""
    return json.loads(json.dumps(out.to_dict()))


def _producer(in_type, field: str, ref: dict) -> StageName:
    """The stage a ``<field>_from`` reference names; logs before the name was written
    (``photos_from``) are told by the field's type: the stage whose output type it is."""
    if "stage" in ref:
        return StageName(ref["stage"])
    hint = typing.get_type_hints(in_type)[field]
    return next(s.name for s in STAGES.values() if s.output_type is hint)


def _resolve(name: str, data: dict, inputs: dict, outputs: dict, rendered: dict | None = None):
    """The stage input object from its record. A field referred to (``<field>_from``) is the
    output it names: decoded from its record, or, for a stage recorded by digest (``rerun``:
    the capture's photos), that stage run again on its own recorded input and checked against
    the digest (``rendered`` caches what was re-run in this replay)."""
    in_type = STAGES[StageName(name)].input_type
    rendered = {} if rendered is None else rendered
    data = dict(data)
    for key in [k for k in data if k.endswith("_from")]:
        field, r = key[:-5], data.pop(key)
        producer = STAGES[_producer(in_type, field, r)]
        ref = (r["iteration"], producer.name.value, r["call"])
        if ref not in outputs or "data" not in outputs[ref] or (producer.rerun and ref not in inputs):
            raise UnresolvedInput(f"{name}'s {field} is {ref[1]} {ref[0]}/{ref[2]}'s output, which the log lacks")
        if not producer.rerun:
            data[field] = outputs[ref]["data"]
            continue
        if ref not in rendered:
            rendered[ref] = producer.run(_resolve(ref[1], inputs[ref]["data"], inputs, outputs, rendered))
        if _as_recorded(rendered[ref]) != outputs[ref]["data"]:
            raise UnresolvedInput(f"{ref[1]} {ref[0]}/{ref[2]} no longer reproduces its recorded output")
        data[field] = rendered[ref]
    return in_type.from_dict(data)


def replay(path, stage: str | None = None, iteration: int | None = None) -> tuple[list[ReplayRow], str]:
    """Run every recorded stage again from its recorded input and compare with its output.

    Parameters
    ----------
    path : str or Path
        The MCAP log.
    stage : str, optional
        Only this stage (a ``StageName`` value).
    iteration : int, optional
        Only this iteration.

    Returns
    -------
    (list of ReplayRow, str)
        One row per stage call (stage, iteration, call, match, largest relative difference,
        note), and how the log ended (complete, or truncated and where).

    Raises
    ------
    InputError
        The file is not MCAP, or is corrupt (``mcap_log.read_log`` says where): a stage
        replayed from a changed byte would prove nothing; or its ``/stage/`` topics are not
        the recorder's (``mcap_log.stage_messages``).
    """
    from uavplan.mapping.errors import InputError

    contents = read_log(path)
    if contents.corrupt:
        raise InputError(f"corrupt log: {contents.corrupt}", str(path))
    inputs: dict[tuple, dict] = {}  # (iteration, stage, call) -> the record
    outputs: dict[tuple, dict] = {}
    for topic, msg in stage_messages(contents, str(path)):
        key = (msg["iteration"], msg["stage"], msg["call"])
        (inputs if topic.endswith("/input") else outputs)[key] = msg
    rows: list = []
    rendered: dict[tuple, object] = {}
    for key in sorted(inputs):
        it, name, call = key
        if (stage and name != stage) or (iteration is not None and it != iteration):
            continue
        spec = STAGES[StageName(name)]
        if key not in outputs:
            rows.append(ReplayRow(name, it, call, False, math.nan, "no recorded output: the log ends here"))
            continue
        recorded = outputs[key]
        try:
            stage_input = _resolve(name, inputs[key]["data"], inputs, outputs, rendered)
            result = spec.run(stage_input)
            if spec.rerun:
                rendered[key] = result
            got = _as_recorded(result)
        except Exception as e:
            same = "error" in recorded and recorded["error"]["type"] == type(e).__name__
            rows.append(ReplayRow(name, it, call, same, 0.0 if same else math.inf, f"raised {type(e).__name__}"))
            continue
        if "error" in recorded:
            rows.append(
                ReplayRow(name, it, call, False, math.inf, f"recorded {recorded['error']['type']}, replay returned")
            )
            continue
        d = difference(got, recorded["data"])
        rows.append(ReplayRow(name, it, call, d <= FLOAT_RTOL, d))
    if contents.complete:
        ending = "the log is complete"
    else:
        last = next(reversed(inputs)) if inputs else None  # the last recorded, in the log's order
        where = f"iteration {last[0]}, stage {last[1]}" if last else "before any stage"
        ending = f"the log is truncated ({contents.error}): it ends at {where}"
    return rows, ending
