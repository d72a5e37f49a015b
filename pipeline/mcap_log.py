"""The mission log: one MCAP file, written as things happen: our stage records as JSON with
JSON Schemas, the viewing topics as the official Foxglove messages (``pipeline.foxglove_messages``).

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

from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

STAGE_SCHEMA = {
    "title": "uavplan.StageRecord", "type": "object",
    "properties": {"iteration": {"type": "integer"}, "call": {"type": "integer"}, "stage": {"type": "string"},
                   "data": {"type": "object", "properties": {}, "additionalProperties": True},
                   "error": {"type": "object", "properties": {"type": {"type": "string"},
                                                              "message": {"type": "string"}}}},
    "required": ["iteration", "call", "stage"],
}
MISSION_SCHEMA = {"title": "uavplan.MissionRecord", "type": "object", "properties": {}, "additionalProperties": True}


class MissionLog:
    """Writes one mission's MCAP file; ``write`` appends a JSON message and flushes."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb")
        self._writer = Writer(self._file, use_chunking=False, compression=CompressionType.NONE)
        self._writer.start(profile="", library="uavplan")
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._sequence = 0
        self._last_ns = 0
        self._file.flush()

    def write(self, topic: str, schema_name: str, schema: dict, message: dict, log_time_ns: int | None = None) -> None:
        """Append ``message``; its log time is ``log_time_ns`` (the mission's clock), never
        earlier than the previous message's, or the wall clock when not given."""
        if topic not in self._channels:
            if schema_name not in self._schemas:
                self._schemas[schema_name] = self._writer.register_schema(
                    schema_name, "jsonschema", json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, "json", self._schemas[schema_name])
        now = time.time_ns() if log_time_ns is None else max(int(log_time_ns), self._last_ns)
        self._last_ns = now
        self._sequence += 1
        self._writer.add_message(self._channels[topic], now, json.dumps(message).encode(), now, self._sequence)
        self._file.flush()

    def write_encoded(self, topic: str, schema, payload: bytes, log_time_ns: int) -> None:
        """Append an already encoded message under the official schema ``schema`` (a
        ``foxglove.Schema``: name, encoding, data, as the foxglove-sdk ships it)."""
        if topic not in self._channels:
            if schema.name not in self._schemas:
                self._schemas[schema.name] = self._writer.register_schema(schema.name, schema.encoding,
                                                                         bytes(schema.data))
            self._channels[topic] = self._writer.register_channel(topic, schema.encoding, self._schemas[schema.name])
        now = max(int(log_time_ns), self._last_ns)
        self._last_ns = now
        self._sequence += 1
        self._writer.add_message(self._channels[topic], now, payload, now, self._sequence)
        self._file.flush()

    def close(self) -> None:
        self._writer.finish()
        self._file.close()


@dataclass
class LogContents:
    """Every message read (topic, schema name, decoded JSON, log time ns) and how the file ended."""

    messages: list = field(default_factory=list)
    complete: bool = False
    error: str | None = None

    def on(self, prefix: str) -> list:
        return [m for m in self.messages if m[0].startswith(prefix)]


MCAP_MAGIC = b"\x89MCAP0\r\n"


def read_log(path: str | Path) -> LogContents:
    """Read what the file holds; a missing footer or a cut record ends the read, not the program.

    Raises
    ------
    InputError
        The file is not an MCAP file at all (no MCAP magic at its start): not a truncated log.
    """
    from mapping.errors import InputError

    with open(path, "rb") as f:
        if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise InputError("not an MCAP file (no MCAP magic at its start)", str(path))
    out = LogContents()
    schemas, channels = {}, {}
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f).records:
                kind = type(record).__name__
                if kind == "Schema":
                    schemas[record.id] = record.name
                elif kind == "Channel":
                    channels[record.id] = (record.topic, schemas.get(record.schema_id, ""), record.message_encoding)
                elif kind == "Message":
                    topic, schema, encoding = channels[record.channel_id]
                    data = json.loads(record.data) if encoding == "json" else bytes(record.data)
                    out.messages.append((topic, schema, data, record.log_time))
                elif kind == "Footer":
                    out.complete = True
        except Exception as e:  # a truncated log: keep what was read
            out.error = f"{type(e).__name__}: {e}" if str(e) else type(e).__name__
            if type(e).__name__ == "InvalidMagic":
                out.error = "not an MCAP file (no MCAP magic at its start)"
    return out
