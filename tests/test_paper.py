"""The paper's own numbers: Table 1, water loss at 40 kPa.

Table 1 (specimen width 1 mm, 4-32 um, 50 %, fly ash): total water loss at 40 kPa is 0.0293,
0.0578, 0.0870, 0.1158 kg/m^2 for heights 0.1, 0.2, 0.3, 0.4 mm with films of 25, 50, 75,
100 um. CI runs the 0.1 mm case on a narrower specimen (0.4 mm) so that it fits in a minute; the
full 2 mm x 0.2 mm standard case (`benches/paper_table1.py`) gave 0.0572 kg/m^2 (paper 0.0578).
"""

import numpy as np
import pytest

import drysusp as ds
from drysusp import kPa, mm, um

TABLE_1 = {
    0.1: (25, 0.0293, 0.0043),
    0.2: (50, 0.0578, 0.0078),
    0.3: (75, 0.0870, 0.0120),
    0.4: (100, 0.1158, 0.0158),
}


@pytest.mark.parametrize("seed", [1, 2])
def test_water_loss_at_40_kpa_of_a_0_1_mm_specimen_matches_table_1(seed):
    film_um, total, _ = TABLE_1[0.1]
    spec = ds.Specimen.generate(0.4 * mm, 0.1 * mm, "4-32", 0.5, film_um * um, seed)
    scene = ds.Scene.drying(
        spec,
        ds.materials.fly_ash(),
        drying=ds.Drying(p_max=41 * kPa, record_at=[0]),
        front=ds.Front(update="every_k_steps", every_k_steps=5),
    )
    run = scene.run(progress=False)
    loss = run.curve.water_loss_at(40 * kPa)
    # Measured: 0.0278, 0.0281, 0.0279 kg/m^2 for seeds 1-3 (5 % below the paper's 1 mm wide
    # specimens); 10 % leaves room for seed scatter but fails a wrong film, height or front.
    assert loss == pytest.approx(total, rel=0.10, abs=0)
    without = float(np.interp(40 * kPa, run.curve.pressure, run.curve.water_loss_without_film))
    assert without == pytest.approx(loss - 1000.0 * film_um * um, rel=0, abs=1e-12)
