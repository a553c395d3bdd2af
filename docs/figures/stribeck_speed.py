"""The user guide's figure: the simulated critical deviation angle over the shell speed under
Coulomb friction and under the Stribeck law (docs/user_guide.md, "Friction laws").

Run from the repository root: ``python docs/figures/stribeck_speed.py`` (writes
``docs/stribeck_speed.png`` and ``docs/stribeck_speed.csv``; about a minute on 2 cores).
"""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from mvds import Design, FrictionModel
from mvds.sweep import search_many

HERE = Path(__file__).resolve().parent.parent
RPM = math.pi / 30


def main() -> None:
    design = Design()  # Table 2
    rpm = np.linspace(20.0, 200.0, 37)
    laws = {("coulomb_deg", "Coulomb (mu_s 0.1, mu_d 0.08)"): FrictionModel()}
    for v in (0.02, 0.05):
        laws[(f"stribeck_{v * 1e3:g}mm_s_deg", f"Stribeck, v_st = {v * 1e3:g} mm/s, delta = 2")] \
            = FrictionModel(law="stribeck", stribeck_velocity=v)
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    rows = [rpm]
    for (_column, label), fm in laws.items():
        res = search_many(design, rpm[0] * RPM, [{"speed": s * RPM} for s in rpm],
                          friction=fm, horizon=300.0)
        crit = np.degrees(res["critical"])
        rows.append(crit)
        ax.plot(rpm, crit, marker=".", label=label)
    ax.set_xlabel("shell speed (r/min)")
    ax.set_ylabel("critical deviation angle (deg)")
    ax.set_title("Table 2 platform, constant speed, 300 s horizon", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "stribeck_speed.png", dpi=120)
    np.savetxt(HERE / "stribeck_speed.csv", np.column_stack(rows), delimiter=",",
               header="rpm," + ",".join(c for c, _label in laws), fmt="%.6g", comments="")


if __name__ == "__main__":
    main()
