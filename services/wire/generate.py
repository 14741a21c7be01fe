"""Regenerate the gRPC stubs from proto/muzero.proto:

    .venv/bin/python -m services.wire.generate

The .proto is mapped to services/wire/ so that the stubs import each other as services.wire.*.
`tests/test_wire.py` fails when the committed stubs differ from what this writes."""

from __future__ import annotations

import sys
from pathlib import Path

from grpc_tools import protoc

ROOT = Path(__file__).resolve().parents[2]
PROTO = ROOT / "proto" / "muzero.proto"


def generate(out_dir: Path) -> None:
    args = ["protoc", f"-Iservices/wire={PROTO.parent}", f"--python_out={out_dir}", f"--pyi_out={out_dir}",
            f"--grpc_python_out={out_dir}", "services/wire/muzero.proto"]
    if protoc.main(args) != 0:
        raise RuntimeError(f"protoc failed on {PROTO}")


if __name__ == "__main__":
    generate(ROOT)
    print(f"stubs written to {ROOT / 'services' / 'wire'}", file=sys.stderr)
