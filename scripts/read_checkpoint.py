#!/usr/bin/env python3
"""Opens an hrssm checkpoint (checkpoint.pt, checkpoints/frames-<F>.pt) or an exported policy
(.hrssm) from Python: checks the file's frame (magic, format, length, CRC-32C of the archive),
loads the TorchScript archive inside with torch.jit.load, and returns the state dicts as torch
tensors under the names the C++ modules give them (Module::named_parameters / named_buffers).

As a library (python3-torch; the standard library otherwise):
    import sys; sys.path.insert(0, "scripts")
    from read_checkpoint import read_checkpoint
    ck = read_checkpoint("runs/x/checkpoint.pt")
    ck.modules["world_model"]["encoder.convs.0.weight"]   # a torch.Tensor
    ck.optimizers["actor"], ck.meta["frames"]

From the shell:
    python3 scripts/read_checkpoint.py FILE          # parts with their tensor counts, meta keys
    python3 scripts/read_checkpoint.py FILE --json   # the same and the meta record as JSON
    python3 scripts/read_checkpoint.py FILE --tensor world_model/encoder.convs.0.weight
                                                     # adds {shape, dtype, values} (repeatable)
Exit code 2 (with a message) for a file that is missing, not a checkpoint, of a newer format,
truncated or corrupt.
"""

import argparse
import io
import json
import struct
import sys

MAGIC = b"HRSSMCK\x00"
FORMAT = 2  # the newest frame format this reader knows (src/common/checkpoint_frame.h)
HEADER_BYTES = 8 + 4 + 4 + 8  # magic, u32 format, u32 CRC-32C of the payload, u64 payload bytes


class CheckpointError(Exception):
    """A file that cannot be read as an hrssm checkpoint (the message names it and why)."""


class Checkpoint:
    """modules / optimizers: {part name: {tensor name: torch.Tensor}}; meta: the JSON record."""

    def __init__(self, modules, optimizers, meta):
        self.modules = modules
        self.optimizers = optimizers
        self.meta = meta


def _crc32c_table():
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_TABLE = _crc32c_table()


def _crc_register(register, data):
    """Feeds bytes into a reflected CRC-32C register (no initial or final xor)."""
    for b in data:
        register = _TABLE[(register ^ b) & 0xFF] ^ (register >> 8)
    return register


def _zeros_operator(length):
    """The 32 images of the register's bits after `length` zero bytes (feeding zeros is linear)."""
    import torch

    lanes = torch.tensor([1 << j for j in range(32)], dtype=torch.int64)
    table = torch.tensor(_TABLE, dtype=torch.int64)
    for _ in range(length):
        lanes = table[lanes & 0xFF] ^ (lanes >> 8)
    return [int(v) for v in lanes]


def _apply(operator, register):
    out = 0
    for j in range(32):
        if register >> j & 1:
            out ^= operator[j]
    return out


def crc32c(data):
    """CRC-32C (Castagnoli) of bytes. Long inputs run as parallel lanes in torch (one register per
    block, from zero) joined through the zero-feeding operator, since CRC is linear over GF(2)."""
    n = len(data)
    lanes = min(65536, n // 4096)
    if lanes < 2:
        return _crc_register(0xFFFFFFFF, data) ^ 0xFFFFFFFF
    import torch

    block = n // lanes
    table = torch.tensor(_TABLE, dtype=torch.int64)
    grid = torch.frombuffer(bytearray(data[: lanes * block]), dtype=torch.uint8).view(lanes, block)
    registers = torch.zeros(lanes, dtype=torch.int64)
    for i in range(block):
        registers = table[(registers ^ grid[:, i].to(torch.int64)) & 0xFF] ^ (registers >> 8)
    shift = _zeros_operator(block)
    register = 0xFFFFFFFF
    for raw in registers.tolist():
        register = _apply(shift, register) ^ raw
    register = _crc_register(register, data[lanes * block :])
    return register ^ 0xFFFFFFFF


def checked_payload(path):
    """The torch archive inside the file, after checking its frame; a format-1 file (a bare zip,
    from before the frame) is returned whole, unchecked."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise CheckpointError(f"cannot read checkpoint '{path}': {e.strerror}")
    if data[:4] == b"PK\x03\x04":
        return data
    if len(data) < HEADER_BYTES or data[:8] != MAGIC:
        raise CheckpointError(f"'{path}' is not an hrssm checkpoint ({len(data)} bytes, no header)")
    fmt, crc, size = struct.unpack("<IIQ", data[8:HEADER_BYTES])
    if fmt > FORMAT:
        raise CheckpointError(f"checkpoint '{path}' has format {fmt}; this script reads up to {FORMAT}")
    payload = data[HEADER_BYTES:]
    if len(payload) != size:
        raise CheckpointError(
            f"checkpoint '{path}' is truncated or damaged: it holds {len(payload)} of {size} payload bytes")
    if crc32c(payload) != crc:
        raise CheckpointError(f"checkpoint '{path}' is corrupt: its checksum does not match its content")
    return payload


def _attribute_names(module):
    """Names of a TorchScript module's own attributes (the C++ archive writes optimiser state as
    attributes; torch.jit has no listing call for them, its dump has one block per module)."""
    names, inside = [], False
    for line in module._c.dump_to_str(False, False, False).splitlines():
        if not inside:
            inside = line.strip() == "attributes {"
        elif line.strip() == "}":
            break
        elif " = " in line:
            names.append(line.split(" = ")[0].strip())
    return names


def _state(part, prefix=""):
    """Parameters, buffers and tensor or number attributes of an archive part, by the C++
    module's dotted names (numbers become 0-dim tensors)."""
    import torch

    tensors = {prefix + n: t for n, t in part.named_parameters(recurse=False)}
    tensors.update({prefix + n: t for n, t in part.named_buffers(recurse=False)})
    for name in _attribute_names(part):
        value = part._c.getattr(name)
        if isinstance(value, torch.Tensor):
            tensors[prefix + name] = value
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            tensors[prefix + name] = torch.tensor(value)
    for name, child in part.named_children():
        tensors.update(_state(child, prefix + name + "."))
    return tensors


def read_checkpoint(path):
    payload = checked_payload(path)
    import torch  # after the frame check: a damaged file is refused without loading torch

    try:
        archive = torch.jit.load(io.BytesIO(payload), map_location="cpu")
    except RuntimeError as e:
        raise CheckpointError(f"checkpoint '{path}' has an unreadable archive: {str(e).splitlines()[0]}")
    modules, optimizers = {}, {}
    for name, part in archive.named_children():
        kind, _, part_name = name.partition("/")
        if kind == "module":
            modules[part_name] = _state(part)
        elif kind == "optimizer":
            optimizers[part_name] = _state(part)
    meta = json.loads(archive.meta) if hasattr(archive, "meta") else {}
    return Checkpoint(modules, optimizers, meta)


def _tensor(ck, spec):
    part, _, name = spec.partition("/")
    for group in (ck.modules, ck.optimizers):
        if part in group and name in group[part]:
            return group[part][name]
    raise CheckpointError(f"no tensor '{spec}' (PART/NAME, e.g. world_model/encoder.convs.0.weight)")


def _summary(ck, specs):
    parts = {}
    for title, group in (("module", ck.modules), ("optimizer", ck.optimizers)):
        for name, tensors in group.items():
            parts[f"{title}/{name}"] = {"tensors": len(tensors), "values": sum(t.numel() for t in tensors.values())}
    out = {"parts": parts, "meta": ck.meta}
    if specs:
        out["tensors"] = {}
        for spec in specs:
            t = _tensor(ck, spec)
            out["tensors"][spec] = {"shape": list(t.shape), "dtype": str(t.dtype).replace("torch.", ""),
                                    "values": t.reshape(-1).tolist()}
    return out


def main(argv):
    parser = argparse.ArgumentParser(description="Read an hrssm checkpoint or exported policy from Python.")
    parser.add_argument("file", help="checkpoint.pt, checkpoints/frames-<F>.pt or an exported .hrssm")
    parser.add_argument("--json", action="store_true", help="print parts, meta (and tensors) as one JSON object")
    parser.add_argument("--tensor", metavar="PART/NAME", action="append", default=[],
                        help="add one tensor as {shape, dtype, values} to the JSON (repeatable)")
    args = parser.parse_args(argv)
    try:
        summary = _summary(read_checkpoint(args.file), args.tensor)
    except CheckpointError as e:
        print(f"read_checkpoint: {e}", file=sys.stderr)
        return 2
    if args.json or args.tensor:
        print(json.dumps(summary, sort_keys=True))
    else:
        for name, counts in summary["parts"].items():
            print(f"{name}: {counts['tensors']} tensors, {counts['values']} values")
        print("meta: " + ", ".join(sorted(summary["meta"])))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
