"""Calibrate the inertias the paper does not give (docs/model.md#inertia-calibration).

    python -m trailer_gym.trailer.calibration

Finds theta_x and theta_z such that the 4-DoF linear model with the Fig. 5 parameters is unstable
exactly for 10 <= v <= 26 m/s (Fig. 5b: "approx. between 10 and 26 m/s"), then sets theta_y from a
homogeneous box of width W = 2.0 m: for a box, theta_x + theta_z - theta_y = m W^2 / 6. The
TrailerParams defaults are this script's output rounded to 0.1 kg m^2 (a test re-runs it).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import fsolve

from trailer_gym.trailer.analysis import unstable_speed_range
from trailer_gym.trailer.params import TrailerParams

TARGET_WINDOW = (10.0, 26.0)  # m/s, read off Fig. 5b
BOX_WIDTH = 2.0  # m, body width of the box that fixes theta_y (pitch decouples: it moves no root of Fig. 5)


def window_error(inertias: np.ndarray, base: TrailerParams) -> np.ndarray:
    tx, tz = inertias
    params = base.replace(theta_x=tx, theta_z=tz, theta_y=max(tx, tz))  # theta_y does not enter
    windows = unstable_speed_range(params, v_min=2.0, v_max=60.0)
    if len(windows) != 1:
        return np.array([1e3, 1e3])
    return np.array(windows[0]) - np.array(TARGET_WINDOW)


def calibrate(base: TrailerParams | None = None, guess: tuple[float, float] = (1750.0, 2970.0)) -> dict[str, float]:
    base = TrailerParams() if base is None else base
    (tx, tz), info, ier, msg = fsolve(window_error, np.array(guess), args=(base,), full_output=True, xtol=1e-12)
    if ier != 1:
        raise RuntimeError(f"calibration did not converge: {msg}")
    ty = tx + tz - base.m * BOX_WIDTH**2 / 6
    return {"theta_x": float(tx), "theta_y": float(ty), "theta_z": float(tz)}


def main(argv: list[str] | None = None) -> None:
    """``python -m trailer_gym.trailer.calibration``: print the calibrated inertias and the window they give."""
    import argparse

    argparse.ArgumentParser(prog="python -m trailer_gym.trailer.calibration",
                            description=f"Calibrate theta_x, theta_z of the default trailer so that the 4-DoF "
                                        f"unstable speed window is {TARGET_WINDOW} m/s (theta_y: a box of width "
                                        f"{BOX_WIDTH} m); prints the values. No arguments.",
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter).parse_args(argv)
    result = calibrate()
    for name, value in result.items():
        print(f"{name} = {value:.1f} kg m^2")
    params = TrailerParams(**{k: round(v, 1) for k, v in result.items()})
    print("unstable window with the rounded values:", unstable_speed_range(params))


if __name__ == "__main__":
    main()
