"""matplotlib, imported only when a picture is asked for (the ``plot`` extra)."""

from __future__ import annotations

from .errors import InputError


def pyplot(needs: str = "--plot"):
    """``matplotlib.pyplot`` with a file-only backend, or a clear error saying how to install
    it; ``needs`` names what asked for the picture (``--plot``, ``jaccli draw``)."""
    try:
        import matplotlib
    except ImportError:
        raise InputError(f"{needs} needs matplotlib (the 'plot' extra): pip install 'jaccli[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
