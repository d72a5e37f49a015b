"""The mission log: one MCAP file, written as things happen: our stage records as JSON with
JSON Schemas, the viewing topics as the official Foxglove messages (``pipeline.log.foxglove_messages``).

Records are written unchunked and the file is flushed after every message, so a mission that
dies (even killed) leaves a log readable up to its last completed stage; the reader tolerates
a file without footer. Stage topics are ``/stage/<name>/input`` and ``/stage/<name>/output``.
The reader decodes JSON messages and keeps others (protobuf) as bytes.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, DataEnd, Footer, Header, Message, Schema, Statistics
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from uavplan.pipeline.log.topics import stage_topic

STAGE_SCHEMA = {
    "title": "uavplan.StageRecord",
    "type": "object",
    "properties": {
        "iteration": {"type": "integer"},
        "call": {"type": "integer"},
        "stage": {"type": "string"},
        "data": {"type": "object", "properties": {}, "additionalProperties": True},
        "error": {"type": "object", "properties": {"type": {"type": "string"}, "message": {"type": "string"}}},
    },
    "required": ["iteration", "call", "stage"],
}
LIBRARY = "uavplan"
"""The MCAP header's library of our logs: the reader checks what this writer guarantees (message
sequence numbers 1, 2, 3 ... with none missing, every schema registered before its channel)
only in files that say they are ours."""
MISSION_SCHEMA = {"title": "uavplan.MissionRecord", "type": "object", "properties": {}, "additionalProperties": True}


class MissionLog:
    """Writes one mission's MCAP file; ``write`` appends a JSON message and flushes.

    Parameters
    ----------
    path : str or Path
        The file; it must not exist, unless ``replace``.
    numbered : bool
        ``path`` is a default name: the first free ``stem-K.mcap`` is taken if it exists.
    replace : bool
        Replace an existing file that no running mission is writing (``--force``).
    flag : str
        The option the path came from, for messages.
    """

    def __init__(self, path: str | Path, *, numbered: bool = False, replace: bool = False, flag: str = "--log"):
        from uavplan.pipeline.files import create_output

        # created exclusively and locked while written (pipeline.files.create_output): two
        # missions never share a log, and a default name is taken atomically
        self._file, self.path = create_output(path, flag, numbered=numbered, replace=replace)
        # the data section's CRC (checked on reading): a changed byte in a finished log is found
        self._writer = Writer(self._file, use_chunking=False, compression=CompressionType.NONE, enable_data_crcs=True)
        self._writer.start(profile="", library=LIBRARY)
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._sequence = 0
        self._last_ns = 0
        self._file.flush()

    def write(self, topic: str, schema_name: str, schema: dict, message: dict, log_time_ns: int | None = None) -> None:
        """Append ``message``; its log time is ``log_time_ns`` (the mission's clock), never
        earlier than the previous message's, or the wall clock when not given.

        Parameters
        ----------
        topic : str
            The topic.
        schema_name : str
            The JSON schema's name.
        schema : dict
            The JSON schema.
        message : dict
            The message.
        log_time_ns : int, optional
            Its log time (ns).
        """
        if topic not in self._channels:
            if schema_name not in self._schemas:
                self._schemas[schema_name] = self._writer.register_schema(
                    schema_name, "jsonschema", json.dumps(schema).encode()
                )
            self._channels[topic] = self._writer.register_channel(topic, "json", self._schemas[schema_name])
        now = time.time_ns() if log_time_ns is None else max(int(log_time_ns), self._last_ns)
        self._last_ns = now
        self._sequence += 1
        self._writer.add_message(self._channels[topic], now, json.dumps(message).encode(), now, self._sequence)
        self._file.flush()

    def write_encoded(self, topic: str, schema, payload: bytes, log_time_ns: int) -> None:
        """Append an already encoded message under the official schema ``schema`` (a
        ``foxglove.Schema``: name, encoding, data, as the foxglove-sdk ships it).

        Parameters
        ----------
        topic : str
            The topic.
        schema : foxglove.Schema
            The SDK's schema.
        payload : bytes
            The encoded message.
        log_time_ns : int
            Its log time (ns).
        """
        if topic not in self._channels:
            if schema.name not in self._schemas:
                self._schemas[schema.name] = self._writer.register_schema(
                    schema.name, schema.encoding, bytes(schema.data)
                )
            self._channels[topic] = self._writer.register_channel(topic, schema.encoding, self._schemas[schema.name])
        now = max(int(log_time_ns), self._last_ns)
        self._last_ns = now
        self._sequence += 1
        self._writer.add_message(self._channels[topic], now, payload, now, self._sequence)
        self._file.flush()

    def close(self) -> None:
        """Write the summary and the footer (CRCs included): the file is complete."""
        self._writer.finish()
        self._file.close()


@dataclass
class LogContents:
    """Every message read (topic, schema name, decoded JSON, log time ns) and how the file ended:
    ``complete`` (footer read, CRC checked), truncated (``error`` says where the stream ended:
    expected after a kill) or ``corrupt`` (a record that cannot be what the writer wrote: a
    decode error, a CRC mismatch, or any error before the end of a finished file; says where)."""

    messages: list = field(default_factory=list)
    complete: bool = False
    error: str | None = None
    corrupt: str | None = None

    @property
    def state(self) -> str:
        if self.corrupt:
            return f"corrupt ({self.corrupt})"
        return "complete" if self.complete else f"truncated ({self.error})"

    def on(self, prefix: str) -> list:
        """The messages whose topic starts with ``prefix``.

        Parameters
        ----------
        prefix : str
            A topic prefix (``/stage/``).

        Returns
        -------
        list of tuple
            (topic, schema name, message, log time ns).
        """
        return [m for m in self.messages if m[0].startswith(prefix)]


MCAP_MAGIC = b"\x89MCAP0\r\n"


def read_log(path: str | Path) -> LogContents:
    """Read what the file holds; a missing footer or a cut record ends the read, not the program.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    LogContents
        The messages, and whether the file is complete, truncated or corrupt (and where).

    Raises
    ------
    InputError
        The file is not an MCAP file at all (no MCAP magic at its start): not a truncated log.
    """
    from uavplan.mapping.errors import InputError
    from uavplan.pipeline.files import check_input_file

    check_input_file(path, "an MCAP log")
    with open(path, "rb") as f:
        if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise InputError("not an MCAP file (no MCAP magic at its start)", str(path))
    size = Path(path).stat().st_size
    with open(path, "rb") as f:
        f.seek(max(size - len(MCAP_MAGIC), 0))
        finished = size > len(MCAP_MAGIC) and f.read() == MCAP_MAGIC  # a finished file ends with the magic again
    out = LogContents()
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str, str]] = {}  # id -> topic, schema name, encoding
    seen: set[str] = set()
    data_end, ours = 0, False
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                kind = type(record).__name__
                seen.add(kind)
                if isinstance(record, DataEnd):
                    data_end = f.tell()
                    _check_data_end(f, data_end)
                if isinstance(record, Statistics) and record.message_count != len(out.messages):
                    raise _Corrupt(f"the summary counts {record.message_count} messages, {len(out.messages)} were read")
                if isinstance(record, Header):
                    ours = record.library == LIBRARY
                elif isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    if ours and record.schema_id not in schemas:
                        raise _Corrupt(
                            f"channel {record.topic} names schema {record.schema_id}, never registered "
                            f"(near byte {f.tell()}): a record is missing before it"
                        )
                    channels[record.id] = (record.topic, schemas.get(record.schema_id, ""), record.message_encoding)
                elif isinstance(record, Message):
                    if record.channel_id not in channels:
                        raise _Corrupt(
                            f"message {len(out.messages) + 1} names channel {record.channel_id}, "
                            f"never registered (near byte {f.tell()})"
                        )
                    topic, schema, encoding = channels[record.channel_id]
                    if ours and record.sequence != len(out.messages) + 1:  # the writer numbers them 1, 2, ...
                        raise _Corrupt(
                            f"message {len(out.messages) + 1} on {topic} (near byte {f.tell()}) carries sequence "
                            f"number {record.sequence}: {record.sequence - len(out.messages) - 1} message(s) "
                            "missing before it"
                            if record.sequence > len(out.messages) + 1
                            else f"message {len(out.messages) + 1} on {topic} (near byte {f.tell()}) carries "
                            f"sequence number {record.sequence} again: a record repeated"
                        )
                    try:
                        data = json.loads(record.data) if encoding == "json" else bytes(record.data)
                    except ValueError as e:
                        raise _Corrupt(
                            f"message {len(out.messages) + 1} on {topic} (near byte {f.tell()}) "
                            f"is not the JSON written: {e}"
                        ) from None
                    out.messages.append((topic, schema, data, record.log_time))
                elif isinstance(record, Footer):
                    if "DataEnd" not in seen:
                        raise _Corrupt("a footer without the end of the data section before it")
                    if record.summary_start and record.summary_start != data_end:
                        raise _Corrupt(
                            f"the footer puts the summary at byte {record.summary_start}, "
                            f"the data section ends at byte {data_end}"
                        )
                    out.corrupt = _summary_crc_error(path, f.tell(), record)
                    short = f.tell() + len(MCAP_MAGIC) - size  # the closing magic's bytes missing
                    out.complete = short <= 0
                    if short > 0:  # cut in the last 8 bytes: as after a kill, not a finished file
                        out.error = f"the file ends {short} bytes short of its closing magic"
        except _Corrupt as e:
            out.corrupt = str(e)
        except Exception as e:
            what = f"{type(e).__name__}: {e}" if str(e) else type(e).__name__
            if type(e).__name__ == "CRCValidationError":
                out.corrupt = f"the data section's CRC does not match ({what}): a byte changed after writing"
            elif finished or f.tell() < size:
                out.corrupt = f"{what} near byte {f.tell()} of {size}, after {len(out.messages)} messages"
            else:  # the stream ran out mid-record: cut off, as a killed mission leaves it
                out.error = f"{what}; readable up to message {len(out.messages)}"
        if out.corrupt:
            out.complete = False
    return out


FOOTER_BYTES = 1 + 8 + 8 + 8 + 4  # opcode, record length, summary_start, summary_offset_start, summary_crc


def _summary_crc_error(path, footer_end: int, footer) -> str | None:
    """The summary section's CRC (MCAP spec: from the summary's start through the footer's
    ``summary_offset_start``), checked here since the stream reader does not, and the closing
    magic after the footer (all of it, or a piece of it cut off); None if both hold."""
    import zlib

    footer_at = footer_end - FOOTER_BYTES
    with open(path, "rb") as f:
        f.seek(footer_end)
        closing = f.read()
        if closing != MCAP_MAGIC[: len(closing)] or len(closing) > len(MCAP_MAGIC):
            return f"the closing magic after the footer (byte {footer_end}) is damaged"
        if not footer.summary_crc or not footer.summary_start:
            return None
        f.seek(footer.summary_start)
        covered = f.read(footer_at + FOOTER_BYTES - 4 - footer.summary_start)
    if footer.summary_start > footer_at or zlib.crc32(covered) != footer.summary_crc:
        return "the summary section's CRC does not match: a byte changed after writing"
    return None


def _check_data_end(f, end: int) -> None:
    """The DataEnd record's length field must say 4 (its CRC): the stream reader ignores it."""
    import struct

    here = f.tell()
    f.seek(end - 12)
    length = struct.unpack("<Q", f.read(8))[0]
    f.seek(here)
    if length != 4:
        raise _Corrupt(f"the end of the data section (byte {end - 13}) declares {length} bytes, not 4")


class _Corrupt(Exception):
    """A record read whole that cannot be what the writer wrote."""


SUMMARY_KEYS: dict[str, type | tuple[type, ...]] = {
    "outcome": str,
    "reason": str,
    "iterations": int,
    "distance_m": (int, float),
    "energy_used_j": (int, float),
}
"""The ``/mission/summary`` keys ``uavplan log`` prints, and their JSON types."""


def stage_messages(contents: LogContents, source: str) -> list[tuple[str, dict]]:
    """The ``/stage/`` messages, each checked to have the shape the recorder writes: an object
    with whole numbers ``iteration`` and ``call`` >= 0, ``stage`` a stage's name matching the
    topic ``/stage/<stage>/input`` or ``/output``, and ``data`` (an output may hold ``error``
    instead). A log of another producer with topics of that name is refused, not misread.

    Parameters
    ----------
    contents : LogContents
        What ``read_log`` read.
    source : str
        The file, for messages.

    Returns
    -------
    list of (str, dict)
        (topic, message) in the log's order.

    Raises
    ------
    InputError
        A message of another shape (its number, topic and what is wrong).
    """
    from uavplan.mapping.errors import InputError
    from uavplan.mission.stages import StageName

    names = {s.value for s in StageName}
    out = []
    for k, (topic, _, msg, _) in enumerate(contents.messages, start=1):
        if not topic.startswith("/stage/"):
            continue
        problem = _stage_shape_problem(topic, msg, names)
        if problem:
            raise InputError(f"not a uavplan stage record: message {k} on {topic} {problem}", source)
        out.append((topic, msg))
    return out


def _stage_shape_problem(topic: str, msg, names: set[str]) -> str | None:
    """What is wrong with one ``/stage/`` message's shape (None: it is as the recorder writes it)."""
    if not isinstance(msg, dict):
        return f"is {type(msg).__name__}, not a JSON object"
    for key in ("iteration", "call"):
        v = msg.get(key)
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            return f"has {key} {v!r}, not a whole number >= 0"
    if msg.get("stage") not in names:
        return f"names stage {msg.get('stage')!r}; the stages are {', '.join(sorted(names))}"
    side = topic.rsplit("/", 1)[-1]
    if side not in ("input", "output") or topic != stage_topic(msg["stage"], side):
        return f"names stage {msg['stage']!r}, but its topic is not /stage/{msg['stage']}/input or /output"
    if not isinstance(msg.get("data"), dict) and not (side == "output" and isinstance(msg.get("error"), dict)):
        return "has no data object" + (" (nor an error)" if side == "output" else "")
    return None


def summary_problem(summary) -> str | None:
    """What is wrong with a ``/mission/summary`` message for ``uavplan log`` (None: it has every
    key of ``SUMMARY_KEYS`` with its type).

    Parameters
    ----------
    summary : object
        The decoded message.

    Returns
    -------
    str or None
        The problem, named.
    """
    if not isinstance(summary, dict):
        return f"is {type(summary).__name__}, not a JSON object"
    for key, kind in SUMMARY_KEYS.items():
        v = summary.get(key)
        if not isinstance(v, kind) or isinstance(v, bool):
            return f"has {key} {v!r}"
    return None
