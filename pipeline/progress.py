"""Progress bars on long work, shown only on a terminal: a redirected log gets no carriage-return
frames (tqdm's ``disable=None`` leaves the bar out when the stream is not a TTY)."""

from __future__ import annotations

from tqdm import tqdm


def progress(iterable=None, **kwargs):
    """``tqdm`` that draws only when standard error is a terminal.

    Parameters
    ----------
    iterable : iterable, optional
        What to iterate over.
    **kwargs
        Passed to ``tqdm``.

    Returns
    -------
    tqdm.tqdm
        The bar (disabled when standard error is not a terminal).
    """
    return tqdm(iterable, disable=None, **kwargs)
