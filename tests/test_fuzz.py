"""Random valid parameters and perturbations: the run either stays finite or ends with a cause."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from trailer_gym import Obstacle, TrailerParams, initial_state, simulate
from trailer_gym.trailer.analysis import rk4_stable_dt
from trailer_gym.trailer import kernel as core

FAILURES = set(core.STATUS_NAMES) - {"ok"}  # every cause a run may end with (hitch_overtravel, stopped included)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    k=st.floats(5e3, 2e5), c=st.floats(0.0, 8e3), k1=st.one_of(st.just(float("inf")), st.floats(2e3, 1e6)),
    f=st.floats(-0.2, 1.5), e=st.floats(-0.5, 2.5), D=st.floats(0.3, 1.2), v=st.floats(3.0, 45.0),
    phi=st.floats(-0.4, 0.4), psi_d=st.floats(-1.0, 1.0), d0=st.one_of(st.none(), st.floats(0.01, 0.25)),
)
def test_random_runs_stay_finite_or_end_with_a_cause(k, c, k1, f, e, D, v, phi, psi_d, d0):
    params = TrailerParams(k=k, c=c, k1=k1, f=f, e=e, D=D)
    dt = min(1e-3, 0.5 * rk4_stable_dt(params, v))
    obstacle = None if d0 is None else Obstacle(d0, distance=3.0)
    res = simulate(params, 3.0, dt=dt, x0=initial_state(v, phi=phi, psi_d=psi_d), speed=v, obstacle=obstacle)
    for arr in (res.t, res.q, res.qd, res.wheel_loads, res.v, res.s):
        assert np.all(np.isfinite(arr))
    # the road only pushes, up to the smoothing of eq. (9): F H(F) >= -0.28 eps_force
    assert np.all(res.wheel_loads >= -0.3 * params.force_smoothing)
    if res.status == "ok":
        assert res.t[-1] == 3.0
    else:
        assert res.status in FAILURES and res.status_time <= 3.0 + 1e-9
