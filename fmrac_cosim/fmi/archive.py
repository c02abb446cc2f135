"""Opening an FMU file: checks, model description, extraction to a private folder."""

from __future__ import annotations

import shutil
import tempfile
import weakref
import zipfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
from fmpy.model_description import ModelDescription

from ..errors import FmuError


@dataclass
class FmuArchive:
    """An FMU extracted to its own temporary folder; ``close`` removes the folder."""

    path: Path
    model_description: ModelDescription
    unzip_dir: Path

    def __post_init__(self) -> None:
        # removes the folder on close(), or when a forgotten archive is collected or at exit
        self._remove = weakref.finalize(self, shutil.rmtree, self.unzip_dir, ignore_errors=True)

    @property
    def fmi_version(self) -> int:
        return int(self.model_description.fmiVersion.split(".")[0])

    def close(self) -> None:
        self._remove()


def read_description(path: Path) -> ModelDescription:
    """The FMU's model description, or an FmuError that says what is wrong with the file."""
    if not path.is_file():
        raise FmuError(f"{path}: FMU not found")
    if not zipfile.is_zipfile(path):
        raise FmuError(f"{path}: not an FMU (not a zip archive)")
    with zipfile.ZipFile(path) as zf:
        if "modelDescription.xml" not in zf.namelist():
            raise FmuError(f"{path}: not an FMU (no modelDescription.xml in the archive)")
        unsafe = next((n for n in zf.namelist() if _escapes(n)), None)
        if unsafe is not None:
            raise FmuError(
                f"{path}: archive entry {unsafe!r} would extract outside the FMU's folder"
            )
    try:
        return fmpy.read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises bare Exceptions for malformed XML
        raise FmuError(f"{path}: malformed modelDescription.xml ({_first_line(exc)})") from exc


def open_fmu(path: Path) -> FmuArchive:
    """Read and extract ``path``; the caller must ``close()`` the archive."""
    description = read_description(path)
    unzip_dir = Path(tempfile.mkdtemp(prefix="fmrac_cosim_"))
    try:
        fmpy.extract(str(path), unzipdir=str(unzip_dir))
    except Exception as exc:
        shutil.rmtree(unzip_dir, ignore_errors=True)
        raise FmuError(f"{path}: cannot extract the archive ({_first_line(exc)})") from exc
    return FmuArchive(path=path, model_description=description, unzip_dir=unzip_dir)


def _escapes(name: str) -> bool:
    """True for an entry name that is absolute, has a drive or goes up with ``..``."""
    parts = name.replace("\\", "/").split("/")
    return name.startswith(("/", "\\")) or ":" in parts[0] or ".." in parts


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]
