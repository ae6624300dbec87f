"""The registry of targets: name -> (caption, plan, checks, draw); Fig. 9 and Fig. 12 reuse
their parents' plans."""

from __future__ import annotations

from .common import Target
from .fig4 import _fig4_checks, _fig4_draw, _fig4_plan
from .fig7 import _fig7_checks, _fig7_draw, _fig7_plan
from .fig8 import _fig8_checks, _fig8_draw, _fig8_plan
from .fig11 import _fig11_checks, _fig11_draw, _fig11_plan, _fig12_draw
from .fig13 import _fig13_checks, _fig13_draw, _fig13_plan
from .fig14 import _fig14_checks, _fig14_draw, _fig14_plan
from .height import _height_checks, _height_draw, _height_plan
from .table1 import _table1_checks, _table1_draw, _table1_plan

TARGETS: dict[str, Target] = {
    t.name: t
    for t in (
        Target(
            "table1",
            "Table 1: water loss at 40 kPa for specimen heights 0.1-0.4 mm (W = 1 mm)",
            _table1_plan,
            _table1_checks,
            _table1_draw,
        ),
        Target(
            "fig4",
            "Fig. 4: capillary pressure build-up, W = 2 mm, H = 0.2 mm, 4-32 um: "
            "local breach at about 35 kPa, air at the bottom at about 56 kPa",
            _fig4_plan,
            _fig4_checks,
            _fig4_draw,
        ),
        Target(
            "fig7",
            "Fig. 7: curves for four seeds at W = 1 mm and four at 2 mm, H = 0.2 mm",
            _fig7_plan,
            _fig7_checks,
            _fig7_draw,
        ),
        Target(
            "fig8",
            "Fig. 8: solution schemes and damping, W = 1 mm, H = 0.2 mm",
            _fig8_plan,
            _fig8_checks,
            _fig8_draw,
        ),
        Target(
            "fig9",
            "Fig. 9: curves for specimen heights 0.1-0.4 mm (the runs of Table 1)",
            _table1_plan,
            _table1_checks,
            _table1_draw,
        ),
        Target(
            "fig11",
            "Fig. 11: curves for three particle size distributions, W = 1 mm",
            _fig11_plan,
            _fig11_checks,
            _fig11_draw,
        ),
        Target(
            "fig12",
            "Fig. 12: arrangements at 0-50 kPa for three particle size distributions",
            _fig11_plan,
            _fig11_checks,
            _fig12_draw,
        ),
        Target(
            "fig13",
            "Fig. 13: arrangements at 30 kPa, a0 1.5 um (50 %) and 3 um (40 %), 2e4 kPa/s",
            _fig13_plan,
            _fig13_checks,
            _fig13_draw,
        ),
        Target(
            "fig14",
            "Fig. 14: curves for a0 1.5 and 3 um, W = 2 mm, 50 %",
            _fig14_plan,
            _fig14_checks,
            _fig14_draw,
        ),
        Target(
            "height",
            "Beyond the paper: H = 0.2-2 mm, the linearity behind Table 1's extrapolation",
            _height_plan,
            _height_checks,
            _height_draw,
        ),
    )
}
