"""The drill string that turns the platform: a torsional wave model (issue 20).

The platform's shell turns with the collars; in a vertical well its speed is the drill
string's torsional stick-slip. :func:`simulate` runs the string (Riemann invariants at the
CFL step, velocity-weakening bit with stiction, prescribed or PI-controlled top drive) and
:class:`mvds.drillstring.term.DrillStringSpeed` is the shell-speed term that puts the
string's speed at the platform into a :class:`mvds.drive.Drive`. The model is in
docs/theory.md, section 22.
"""

from .config import Bit, DrillString, Section, SideFriction, TopDrive
from .modal import first_mode_period, uniform_first_mode_period
from .run import StringRun, dominant_period, simulate

__all__ = ["Bit", "DrillString", "Section", "SideFriction", "StringRun", "TopDrive",
           "dominant_period", "first_mode_period", "simulate", "uniform_first_mode_period"]
