"""The theory manual's figure of the steering sign convention (docs/theory.md, section 23.3):
looking down the hole, the high side up, the block at theta from the low side in the shell's
sense, the correction toward it.

Run from the repository root: ``python docs/figures/well_convention.py`` (writes
``docs/well_convention.png``).
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from mvds.well.figures import plot_convention

HERE = Path(__file__).resolve().parent.parent


def main() -> None:
    ax = plot_convention()
    ax.figure.set_size_inches(5.5, 5.0)
    ax.figure.savefig(HERE / "well_convention.png", dpi=110)
    plt.close(ax.figure)


if __name__ == "__main__":
    main()
