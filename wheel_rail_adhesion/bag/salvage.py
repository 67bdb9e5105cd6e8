"""Reading the intact part of a damaged MCAP recording (a truncated or corrupt file).

rosbags needs an MCAP file's summary and footer; a recording cut short has neither. The
readers here walk the records from the start and keep every complete one before the damage
(MCAP specification: records, chunks and their inner records). They subclass rosbags'
readers (pinned rosbags 0.11.9) and are used by :mod:`wheel_rail_adhesion.bag.reader` only
when rosbags' own reader fails.
"""

from __future__ import annotations

import struct
import sys
from collections.abc import Iterable, Iterator
from io import BytesIO
from typing import Any

import apsw
from rosbags.rosbag2 import Reader, ReaderError
from rosbags.rosbag2.reader import DirectoryReader
from rosbags.rosbag2.storage_mcap import McapReader, decompress
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Reader
from rosbags.serde import SerdeError

if sys.version_info >= (3, 14):  # pragma: no cover - same choice as rosbags
    from compression.zstd import ZstdError
else:
    from backports.zstd import ZstdError

_MCAP_MAGIC = b"\x89MCAP0\r\n"
_OP_HEADER, _OP_FOOTER, _OP_CHUNK, _OP_DATA_END = 0x01, 0x02, 0x06, 0x0F
_CHUNK_INNER_OPS = frozenset({0x03, 0x04, 0x05})  # schema, channel, message (MCAP spec)
_CHUNK_FIXED_HEAD = 8 + 8 + 8 + 4  # start time, end time, uncompressed size, crc


# What a damaged storage file raises while rosbags reads it: rosbags' own errors, and the
# low-level errors of the parsers underneath (struct on MCAP records, apsw on sqlite3,
# lz4 reports a bad frame as RuntimeError, zstd as ZstdError). Only the calls into rosbags
# that read the storage are guarded with it.
STORAGE_ERRORS: tuple[type[Exception], ...] = (
    ReaderError,
    SerdeError,
    struct.error,
    ValueError,
    IndexError,
    EOFError,
    OSError,
    RuntimeError,
    ZstdError,
    apsw.Error,
    TypeError,  # rosbags' MCAP parser calls ord() on an empty read at a cut
    OverflowError,  # a corrupt length field seeks past what an offset can hold
    MemoryError,  # a corrupt length field asks for an absurd read
)


def one_line(err: BaseException) -> str:
    """An exception message on one line, ready to be embedded in another message."""
    text = " ".join(str(err).split())
    return text or type(err).__name__


def scans_mcap(reader: Reader) -> bool:
    """True when ``reader`` reads its storage with the tolerant MCAP reader."""
    return any(isinstance(x, _SalvageMcapReader) for x in getattr(reader.storage, "storages", ()))


class _SalvageMcapReader(McapReader):
    """rosbags' MCAP storage reader, made to read the intact part of a damaged file.

    rosbags needs the MCAP summary and footer at the end of the file; a truncated recording
    has neither. This reader walks the records from the start, stops at the first record
    that is incomplete or corrupt, repairs an uncompressed chunk cut in the middle down to
    its complete records, and lets rosbags scan that intact image. ``damage`` says where the
    file stopped being readable (None when it reached the end of the data section).
    The image is held in memory, which suits the size of rig recordings.
    """

    damage: str | None = None

    def _open(self) -> None:
        assert self.bio
        data = self.bio.read()
        size = len(data)
        if not data.startswith(_MCAP_MAGIC):
            raise ReaderError(f"{self.path.name}: MCAP magic missing, not an MCAP file")
        pos = len(_MCAP_MAGIC)
        if size < pos + 9 or data[pos] != _OP_HEADER:
            raise ReaderError(f"{self.path.name}: MCAP header record missing")
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        pos += 9 + length
        if pos > size:
            raise ReaderError(f"{self.path.name}: MCAP header record truncated")
        data_start = pos

        tail = b""
        while True:
            if pos == size:
                self.damage = f"{self.path.name} ends at byte {size} without MCAP summary"
                break
            if pos + 9 > size:
                self.damage = f"{self.path.name} truncated at byte {size} (record header at {pos})"
                break
            op_ = data[pos]
            (length,) = struct.unpack_from("<Q", data, pos + 1)
            if op_ in {_OP_DATA_END, _OP_FOOTER}:
                break  # the data section is complete
            if op_ == 0 or op_ > _OP_DATA_END:
                self.damage = f"{self.path.name}: invalid record opcode {op_:#04x} at byte {pos}"
                break
            if op_ == _OP_CHUNK:
                problem, tail = _check_chunk(data, pos, length)
                if problem:
                    self.damage = f"{self.path.name}: {problem}"
                    break
            if pos + 9 + length > size:
                self.damage = (
                    f"{self.path.name} truncated at byte {size}, inside the record of "
                    f"{length} bytes starting at byte {pos}"
                )
                break
            pos += 9 + length

        self.bio.close()
        self.bio = BytesIO(data[:pos] + tail)
        self.data_start = data_start
        self.data_end = pos + len(tail)
        self.meta_scan()
        assert self.statistics
        counts = self.statistics.channel_message_counts
        self.connections = [x._replace(msgcount=counts.get(x.id, 0)) for x in self.connections]

    def messages(
        self,
        connections: Iterable[Any],
        start: int | None = None,
        stop: int | None = None,
    ) -> Iterator[tuple[Any, int, bytes]]:
        """All messages of the intact image, in file order (the caller sorts by stamp)."""
        return self.messages_scan(list(connections), start, stop)


def _check_chunk(data: bytes, pos: int, length: int) -> tuple[str | None, bytes]:
    """Check the chunk record at ``pos``: (None, b'') when it is intact, else the problem
    and, for an uncompressed chunk, a rebuilt chunk record with its complete inner records."""
    size = len(data)
    body = pos + 9
    head_end = body + _CHUNK_FIXED_HEAD + 4
    if head_end > size:
        return f"chunk at byte {pos} truncated in its header", b""
    (name_len,) = struct.unpack_from("<I", data, body + _CHUNK_FIXED_HEAD)
    records_at = head_end + name_len + 8
    if records_at > size:
        return f"chunk at byte {pos} truncated in its header", b""
    compression = data[head_end : head_end + name_len].decode("utf-8", "replace")
    (compressed_size,) = struct.unpack_from("<Q", data, records_at - 8)
    truncated = body + length > size or records_at + compressed_size > size
    if compression:
        if truncated:
            return f"{compression} chunk at byte {pos} truncated at byte {size}", b""
        _, _, uncompressed_size, crc = struct.unpack_from("<QQQI", data, body)
        try:
            raw = decompress(
                data[records_at : records_at + compressed_size],
                compression,
                uncompressed_size,
                crc,
            )
        except STORAGE_ERRORS as err:
            return f"corrupt {compression} chunk at byte {pos}: {one_line(err)}", b""
        good = _complete_inner_records(raw)
        if good != len(raw):
            return f"corrupt {compression} chunk at byte {pos} (bad record inside)", b""
        return None, b""

    raw = data[records_at : min(records_at + compressed_size, size)]
    good = _complete_inner_records(raw)
    if not truncated and good == compressed_size:
        return None, b""
    where = f"truncated at byte {size}" if truncated else f"corrupt at byte {records_at + good}"
    problem = f"chunk at byte {pos} {where}; kept its first {good} bytes of complete records"
    if good == 0:
        return problem, b""
    start_time, end_time, _, _ = struct.unpack_from("<QQQI", data, body)
    rebuilt = b"".join(
        (
            struct.pack("<QQQI", start_time, end_time, good, 0),
            struct.pack("<I", 0),  # no compression
            struct.pack("<Q", good),
            raw[:good],
        )
    )
    return problem, bytes([_OP_CHUNK]) + struct.pack("<Q", len(rebuilt)) + rebuilt


def _complete_inner_records(raw: bytes) -> int:
    """Length of the prefix of ``raw`` made of complete schema/channel/message records."""
    pos = 0
    while pos + 9 <= len(raw):
        op_ = raw[pos]
        (length,) = struct.unpack_from("<Q", raw, pos + 1)
        if op_ not in _CHUNK_INNER_OPS or pos + 9 + length > len(raw):
            break
        pos += 9 + length
    return pos


class _SalvageDirectoryReader(DirectoryReader):
    """rosbags' rosbag2 folder reader with the tolerant MCAP storage reader."""

    STORAGE_PLUGINS = {"mcap": _SalvageMcapReader, "sqlite3": Sqlite3Reader}  # noqa: RUF012


class SalvageReader(Reader):
    """rosbags' Reader opening folders with :class:`_SalvageDirectoryReader`."""

    STORAGE_PLUGINS = {"dir": _SalvageDirectoryReader}  # noqa: RUF012


# --- writing ---------------------------------------------------------------------------
