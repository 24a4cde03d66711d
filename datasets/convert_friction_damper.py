"""Convert the measured friction-damper tests (ARTS Laboratory, CC BY-SA 4.0) to a loop CSV.

    python datasets/convert_friction_damper.py PATH/TO/friction-damper-lehigh

Source: "Dataset-Friction-Damper-with-Backlash", ARTS Laboratory (D. Coble, P. Huggins,
L. Cao, J. Ricles, A. Downey), 2022, CC BY-SA 4.0: its `data/dataset-2/characterization
datasets/` tests at 30 lb band tension. The JSON files hold time (s), displacement (in) and
friction force (kip) at 1024 Hz; this script writes one loop per test in SI translational
units (`displacement_m`, `force_n`), keeping every sample of the 2 Hz test, every 2nd of the
1 Hz tests and every 4th of the 0.25 and 0.5 Hz tests (at least 512 samples per cycle).
The output, `friction_damper_loops.csv`, is shipped with clutchfit under the same license
(friction_damper_LICENSE.txt).
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
IN_TO_M = 0.0254
KIP_TO_N = 4448.2216152605
STEP = {0.25: 4, 0.5: 4, 1.0: 2, 2.0: 1}


def main(folder: str) -> None:
    frames = []
    files = sorted(
        Path(folder).glob("*Hz30lbtension*amplitude.json"),
        key=lambda p: tuple(map(float, re.findall(r"[\d.]+(?=Hz|amp)", p.name))),
    )
    for path in files:
        f_hz, a_in = (float(x) for x in re.findall(r"([\d.]+)(?:Hz|amplitude)", path.name))
        d = json.loads(path.read_text())
        a = np.asarray(d["data"], float)[:: STEP[f_hz]]
        frames.append(
            pd.DataFrame(
                {
                    "loop_id": f"{f_hz:g}Hz_{a_in:g}in",
                    "time_s": a[:, 0],
                    "displacement_m": a[:, 1] * IN_TO_M,
                    "force_n": a[:, 2] * KIP_TO_N,
                    "frequency_hz": f_hz,
                }
            )
        )
        print(f"{path.name}: {len(a)} samples")
    df = pd.concat(frames, ignore_index=True)
    header = (
        "# device: banded rotary friction damper with backlash, hydraulic actuator, sinusoidal\n"
        "# source: ARTS Laboratory, Dataset-Friction-Damper-with-Backlash (D. Coble, P. Huggins,"
        " L. Cao, J. Ricles, A. Downey), 2022, dataset-2 characterization tests, 30 lb tension\n"
        "# license: CC BY-SA 4.0 (datasets/friction_damper_LICENSE.txt)\n"
        "# conversion: datasets/convert_friction_damper.py (in -> m, kip -> N, subsampled)\n"
        "# torque_at: output\n"
    )
    out = HERE / "friction_damper_loops.csv"
    out.write_text(header + df.to_csv(index=False, float_format="%.9g"), encoding="utf-8")
    print(f"wrote {out.relative_to(HERE.parent)} ({len(df)} rows, {len(files)} loops)")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "../shared/real-data/friction-damper-lehigh")
