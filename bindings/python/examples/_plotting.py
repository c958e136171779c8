"""What the examples share: matplotlib when it is installed, else a CSV of the data."""
from typing import Any, Optional

import numpy as np


def pyplot_or_csv(output: str, header: str, data: np.ndarray) -> Optional[Any]:
    """matplotlib.pyplot (headless), or None after writing data as CSV next to output."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        out = output.rsplit(".", 1)[0] + ".csv"
        np.savetxt(out, data, delimiter=",", header=header, comments="")
        print(f"matplotlib is not installed; wrote {out}")
        return None
