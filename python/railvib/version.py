"""The version of railvib: written here once.

The package metadata (pyproject.toml, through scikit-build-core's regex provider), the CMake
project (CMakeLists.txt reads this line) and ``railvib.__version__`` all take it from here.
"""

import functools
import hashlib
from pathlib import Path

__version__ = "0.1.0"


def build_fingerprint() -> str:
    """A digest of the installed code itself (every Python module of the package and the
    compiled engine): results computed by another build, even of the same version (a
    development checkout moves between commits), are told apart by it."""
    return _build_fingerprint()


@functools.lru_cache(maxsize=1)
def _build_fingerprint() -> str:
    from . import _core   # its file: beside the modules, or elsewhere in an editable install

    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")) + [Path(_core.__file__).resolve()]:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]
