"""Writing a wheel: a py3-none-any zip of files with its metadata, RECORD and entry points.

Both packages graspgrade builds are written here: the copy of itself that Gradescope's
container installs, and the student kit.  No build backend is needed, so neither needs the
network or setuptools when an instructor builds it.
"""

from __future__ import annotations

import base64
import hashlib
import io
import zipfile


def wheel_name(distribution: str, version: str) -> str:
    return f"{distribution.replace('-', '_')}-{version}-py3-none-any.whl"


def build(distribution: str, version: str, files: dict[str, bytes], metadata: str,
          entry_points: str) -> bytes:
    """The wheel of ``files`` (by their path in site-packages) as bytes."""
    info = f"{distribution.replace('-', '_')}-{version}.dist-info"
    files = dict(files)
    files[f"{info}/METADATA"] = metadata.encode()
    files[f"{info}/WHEEL"] = (b"Wheel-Version: 1.0\nGenerator: graspgrade\n"
                              b"Root-Is-Purelib: true\nTag: py3-none-any\n")
    files[f"{info}/entry_points.txt"] = entry_points.encode()
    record = []
    for name, data in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        record.append(f"{name},sha256={digest},{len(data)}")
    record.append(f"{info}/RECORD,,")
    files[f"{info}/RECORD"] = ("\n".join(record) + "\n").encode()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as wheel:
        for name, data in files.items():
            wheel.writestr(name, data)
    return buffer.getvalue()
