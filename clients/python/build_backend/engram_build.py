"""A PEP 517 build backend for engram-client, in the standard library only.

Why it exists: ``pip install ./clients/python`` must work with no network.
pip builds a package in an isolated environment and downloads the backend
named in ``[build-system] requires`` into it (setuptools, normally), which
fails offline. This backend needs nothing (``requires = []``): it reads the
``[project]`` table of pyproject.toml and zips the pure-Python package into a
wheel, as flit_core does. It also builds the sdist and editable wheels
(PEP 660) so that ``pip install -e`` works.
"""

from __future__ import annotations

import base64
import hashlib
import io
import os
import re
import tarfile
import zipfile
from typing import Any, Dict, List, Optional, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGE = "engram_client"


def _parse_toml_subset(text: str) -> Dict[str, Dict[str, Any]]:
    """Tables of ``key = "string"`` and ``key = ["a", "b"]`` lines: the only
    TOML this project's pyproject.toml uses (tomllib is Python 3.11+)."""
    tables: Dict[str, Dict[str, Any]] = {}
    current: Dict[str, Any] = tables.setdefault("", {})
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip() if '"' not in raw else raw.strip()
        if not line or line.startswith("#"):
            continue
        table = re.fullmatch(r"\[([A-Za-z0-9_.-]+)\]", line)
        if table:
            current = tables.setdefault(table.group(1), {})
            continue
        m = re.fullmatch(r'([A-Za-z0-9_-]+)\s*=\s*(.+)', line)
        if not m:
            raise ValueError(f"pyproject.toml: cannot read line {raw!r}")
        key, value = m.group(1), m.group(2).strip()
        if value.startswith('"'):
            current[key] = re.fullmatch(r'"([^"]*)"', value).group(1)
        elif value.startswith("["):
            current[key] = re.findall(r'"([^"]*)"', value)
        else:
            raise ValueError(f"pyproject.toml: unsupported value {raw!r}")
    return tables


def _project() -> Dict[str, Any]:
    with open(os.path.join(ROOT, "pyproject.toml"), encoding="utf-8") as f:
        text = f.read()
    try:
        import tomllib  # Python 3.11+

        data = tomllib.loads(text)
        project = data["project"]
        extras = project.get("optional-dependencies", {})
    except ImportError:
        tables = _parse_toml_subset(text)
        project = tables["project"]
        extras = tables.get("project.optional-dependencies", {})
    return {"name": project["name"], "version": project["version"],
            "summary": project.get("description", ""),
            "requires_python": project.get("requires-python", ""),
            "dependencies": project.get("dependencies", []),
            "extras": extras, "readme": project.get("readme", "")}


def _dist_name(name: str) -> str:
    return re.sub(r"[-_.]+", "_", name).lower()


def _metadata(p: Dict[str, Any]) -> str:
    lines = ["Metadata-Version: 2.1", f"Name: {p['name']}",
             f"Version: {p['version']}", f"Summary: {p['summary']}"]
    if p["requires_python"]:
        lines.append(f"Requires-Python: {p['requires_python']}")
    for dep in p["dependencies"]:
        lines.append(f"Requires-Dist: {dep}")
    for extra, deps in sorted(p["extras"].items()):
        lines.append(f"Provides-Extra: {extra}")
        for dep in deps:
            lines.append(f'Requires-Dist: {dep}; extra == "{extra}"')
    body = ""
    if p["readme"]:
        with open(os.path.join(ROOT, p["readme"]), encoding="utf-8") as f:
            body = f.read()
        lines.append("Description-Content-Type: text/markdown")
    return "\n".join(lines) + "\n\n" + body


def _wheel_text() -> str:
    return ("Wheel-Version: 1.0\nGenerator: engram_build\n"
            "Root-Is-Purelib: true\nTag: py3-none-any\n")


def _package_files() -> List[Tuple[str, str]]:
    out = []
    base = os.path.join(ROOT, PACKAGE)
    for folder, dirs, files in os.walk(base):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            if name.endswith((".py", ".typed")):
                full = os.path.join(folder, name)
                out.append((full, os.path.relpath(full, ROOT).replace(os.sep,
                                                                      "/")))
    return out


def _record_hash(data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest())
    return "sha256=" + digest.rstrip(b"=").decode("ascii")


def _write_wheel(directory: str, entries: List[Tuple[str, bytes]]) -> str:
    p = _project()
    dist = f"{_dist_name(p['name'])}-{p['version']}"
    info = f"{dist}.dist-info"
    entries = entries + [
        (f"{info}/METADATA", _metadata(p).encode("utf-8")),
        (f"{info}/WHEEL", _wheel_text().encode("utf-8")),
        (f"{info}/top_level.txt", f"{PACKAGE}\n".encode("utf-8")),
    ]
    record = io.StringIO()
    for arcname, data in entries:
        record.write(f"{arcname},{_record_hash(data)},{len(data)}\n")
    record.write(f"{info}/RECORD,,\n")
    wheel_name = f"{dist}-py3-none-any.whl"
    with zipfile.ZipFile(os.path.join(directory, wheel_name), "w",
                         zipfile.ZIP_DEFLATED) as z:
        for arcname, data in entries:
            z.writestr(zipfile.ZipInfo(arcname, (2020, 1, 1, 0, 0, 0)), data)
        z.writestr(zipfile.ZipInfo(f"{info}/RECORD", (2020, 1, 1, 0, 0, 0)),
                   record.getvalue())
    return wheel_name


# ---- PEP 517 hooks ----


def get_requires_for_build_wheel(config_settings: Optional[dict] = None
                                 ) -> List[str]:
    return []


def get_requires_for_build_sdist(config_settings: Optional[dict] = None
                                 ) -> List[str]:
    return []


def get_requires_for_build_editable(config_settings: Optional[dict] = None
                                    ) -> List[str]:
    return []


def prepare_metadata_for_build_wheel(metadata_directory: str,
                                     config_settings: Optional[dict] = None
                                     ) -> str:
    p = _project()
    info = f"{_dist_name(p['name'])}-{p['version']}.dist-info"
    os.makedirs(os.path.join(metadata_directory, info), exist_ok=True)
    with open(os.path.join(metadata_directory, info, "METADATA"), "w",
              encoding="utf-8") as f:
        f.write(_metadata(p))
    with open(os.path.join(metadata_directory, info, "WHEEL"), "w",
              encoding="utf-8") as f:
        f.write(_wheel_text())
    return info


prepare_metadata_for_build_editable = prepare_metadata_for_build_wheel


def build_wheel(wheel_directory: str, config_settings: Optional[dict] = None,
                metadata_directory: Optional[str] = None) -> str:
    entries = []
    for full, arcname in _package_files():
        with open(full, "rb") as f:
            entries.append((arcname, f.read()))
    return _write_wheel(wheel_directory, entries)


def build_editable(wheel_directory: str,
                   config_settings: Optional[dict] = None,
                   metadata_directory: Optional[str] = None) -> str:
    pth = (ROOT + "\n").encode("utf-8")
    return _write_wheel(wheel_directory, [(f"{PACKAGE}_editable.pth", pth)])


def build_sdist(sdist_directory: str,
                config_settings: Optional[dict] = None) -> str:
    p = _project()
    dist = f"{_dist_name(p['name'])}-{p['version']}"
    name = f"{dist}.tar.gz"
    members = ["pyproject.toml", "README.md", "build_backend/engram_build.py"]
    members += [arcname for _, arcname in _package_files()]
    for folder in ("examples",):
        base = os.path.join(ROOT, folder)
        if os.path.isdir(base):
            members += sorted(f"{folder}/{n}" for n in os.listdir(base)
                              if n.endswith(".py"))
    with tarfile.open(os.path.join(sdist_directory, name), "w:gz") as tar:
        for member in members:
            tar.add(os.path.join(ROOT, member), f"{dist}/{member}")
        info = _metadata(p).encode("utf-8")
        ti = tarfile.TarInfo(f"{dist}/PKG-INFO")
        ti.size = len(info)
        tar.addfile(ti, io.BytesIO(info))
    return name
