"""Keep numba's on-disk cache of the kernel consistent with the kernel's sources."""

import hashlib
from pathlib import Path

_HERE = Path(__file__).parent


def _sources_digest() -> str:
    h = hashlib.sha256()
    for path in sorted(_HERE.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def drop_stale_cache() -> None:
    """Delete the kernel's numba cache files if any kernel source changed since they were written."""
    cache = _HERE / "__pycache__"
    stamp = cache / "foilsweep-kernel.sha256"
    digest = _sources_digest()
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    try:
        cache.mkdir(exist_ok=True)
        for path in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            path.unlink()
        stamp.write_text(digest)
    except OSError:
        # a read-only install: numba then caches elsewhere (or not at all), which is safe
        pass
