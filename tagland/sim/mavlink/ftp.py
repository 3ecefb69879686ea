"""MAVLink FTP (FILE_TRANSFER_PROTOCOL) answered so that clients fall back at once: there are no files.

QGroundControl and MAVProxy first try to fetch parameters and component metadata over MAVLink
FTP; unanswered, each request times out (MAVProxy: twice, seconds each) before they use the
parameter protocol. Here a session reset or close is acknowledged, and every other request gets
a NAK: FileNotFound for what names a path, InvalidSession for what reads or writes a session.

Payload layout (common.xml, FILE_TRANSFER_PROTOCOL.payload, little-endian): seq_number u16,
session u8, opcode u8, size u8, req_opcode u8, burst_complete u8, padding u8, offset u32, data[239].
"""

from __future__ import annotations

import struct

OP_TERMINATE_SESSION, OP_RESET_SESSIONS = 1, 2
OP_ACK, OP_NAK = 128, 129
ERR_INVALID_SESSION, ERR_FILE_NOT_FOUND = 4, 10
# opcodes that name a path: ListDirectory, OpenFileRO, CreateFile, RemoveFile, CreateDirectory,
# RemoveDirectory, OpenFileWO, TruncateFile, Rename, CalcFileCRC32
PATH_OPCODES = {3, 4, 6, 10, 11, 12, 13, 14, 15, 16}
_HEADER = struct.Struct("<HBBBBBBI")  # 12 bytes
PAYLOAD_LEN = 251


def reply(payload: bytes | list[int]) -> bytes | None:
    """The 251-byte reply payload to one request payload, or None for one too short to be a request
    (or itself a reply: a server never answers ACK/NAK)."""
    data = bytes(payload)
    if len(data) < _HEADER.size:
        return None
    seq, session, opcode, _size, _req, _burst, _pad, _offset = _HEADER.unpack_from(data)
    if opcode in (OP_ACK, OP_NAK):
        return None
    if opcode in (OP_TERMINATE_SESSION, OP_RESET_SESSIONS):
        kind, body = OP_ACK, b""
    else:
        kind = OP_NAK
        body = bytes([ERR_FILE_NOT_FOUND if opcode in PATH_OPCODES else ERR_INVALID_SESSION])
    head = _HEADER.pack((seq + 1) & 0xFFFF, session, kind, len(body), opcode, 0, 0, 0)
    return (head + body).ljust(PAYLOAD_LEN, b"\0")
