"""Fidelity: one day of the 500 km LEO orbit (config/leo.yaml, chaser only, no thrust) in our
plant (LeoPlant, compiled RK4) and in Basilisk, same constants, same atmosphere, same
spacecraft, 1 s RK4 steps on both sides.  Prints the position difference per force model.

    .venv/bin/python bench/leo_fidelity.py [--duration 86400] [--step 1]

Matching choices (see docs/leo_fidelity.md):

- constants: mu, R_E, J2, omega_E from ``orbit_gnc_core.constants`` on both sides;
- gravity: Basilisk point mass (``createCustomGravObject``) or, for J2, spherical
  harmonics of degree 2 with only C20 = -J2/sqrt(5) (normalised), from a coefficient
  file written to a temporary directory (header: our R_E and mu);
- atmosphere: our ``single_band`` option (the Vallado band holding 500 km, extended to all
  altitudes) == Basilisk ``exponentialAtmosphere`` with baseDensity = rho0 exp(h0/H),
  scaleHeight = H, planetRadius = R_E;
- drag: Basilisk's ``dragDynamicEffector`` (cannonball, cD and A of the scenario, hub
  mass m) uses the *inertial* velocity unless its ``windVelInMsg`` is linked; we compare
  that against ``corotating: false``, and Basilisk + ``zeroWindModel`` with planet omega
  (air co-rotating with the Earth) against ``corotating: true``.

Basilisk holds the density (and wind) message constant over each 1 s step (module
messages are updated once per task step, the RK4 stages only re-evaluate the states);
ours evaluates them at every RK4 stage.  That, not the gravity, sets the drag-case residual.
"""
from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

import numpy as np

from orbit_gnc_core.constants import earth_constants
from orbit_gnc_core.dynamics.atmosphere import ExponentialAtmosphere
from orbit_gnc_core.leo.force_model import LeoForceModel
from orbit_gnc_core.leo.plant import LeoPlant
from orbit_gnc_core.scenario import load_scenario

#: case name -> (J2 on, drag on, co-rotating atmosphere)
CASES = {
    'gravity': (False, False, False),
    'j2': (True, False, False),
    'j2_drag': (True, True, False),
    'j2_drag_corotating': (True, True, True),
}
DAY_S = 86400.0


def base_scenario():
    """config/leo.yaml with the single-band atmosphere (what Basilisk can represent)."""
    return load_scenario('leo', {'atmosphere': {'model': 'single_band'}})


def atmosphere_band(sc):
    """(h0 [m], rho0 [kg/m^3], H [m]) of the single band our plant uses."""
    row = ExponentialAtmosphere.single_band(float(sc['orbit']['altitude_m'])).table_km[0]
    return 1e3 * float(row[0]), float(row[1]), 1e3 * float(row[2])


def initial_chaser_state(sc):
    """ECI (r [m], v [m/s]) of the scenario's chaser at t = 0."""
    return LeoPlant.from_scenario(sc).chaser_eci()


def our_plant(sc, case, r0, v0, plant_step_s=1.0):
    """A LeoPlant with the chaser at (r0, v0) and the forces of ``case``; the reference row is a copy."""
    use_j2, use_drag, corotating = CASES[case]
    craft = sc['spacecraft']
    earth = earth_constants({**(sc.get('constants') or {}), **({} if use_j2 else {'j2': 0.0})})
    ballistic = craft['drag_coefficient'] * craft['area_m2'] / craft['mass_kg'] if use_drag else 0.0
    fm = LeoForceModel(earth=earth, ballistic_m2_kg=ballistic,
                       atmosphere=ExponentialAtmosphere.single_band(float(sc['orbit']['altitude_m'])),
                       corotating=corotating, reference_model='j2')
    rv = np.vstack((np.concatenate((r0, v0)),) * 2)
    return LeoPlant(fm, rv, craft['mass_kg'], [0.0, 0.0, 0.0], plant_step_s=plant_step_s)


def propagate_ours(sc, case, r0, v0, duration_s=DAY_S, step_s=1.0):
    """Propagate with our compiled RK4; returns (r [m], v [m/s], wall [s], steps)."""
    plant = our_plant(sc, case, r0, v0, step_s)
    plant.step(np.zeros(3), 10.0 * step_s)          # load / compile the numba kernel
    plant = our_plant(sc, case, r0, v0, step_s)
    t0 = time.perf_counter()
    plant.step(np.zeros(3), duration_s)
    wall = time.perf_counter() - t0
    r, v = plant.chaser_eci()
    return r, v, wall, int(round(duration_s / step_s))


def _c20_file(directory, earth):
    path = os.path.join(directory, 'c20_only.csv')
    c20 = float(-earth.j2 / np.sqrt(5.0))
    rows = [f'{earth.r_eq_m!r},{earth.mu_m3_s2!r},0.0,2,2,1,0,0',
            '0,0,1.0,0.0', '1,0,0.0,0.0', '1,1,0.0,0.0',
            f'2,0,{c20!r},0.0', '2,1,0.0,0.0', '2,2,0.0,0.0']
    with open(path, 'w') as fh:
        fh.write('\n'.join(rows) + '\n')
    return path


def propagate_basilisk(sc, case, r0, v0, duration_s=DAY_S, step_s=1.0):
    """Same case in Basilisk (spacecraft hub, RK4, 1 s task); returns (r, v, wall [s], steps)."""
    from Basilisk.architecture import messaging
    from Basilisk.simulation import dragDynamicEffector, exponentialAtmosphere, spacecraft
    from Basilisk.utilities import SimulationBaseClass, macros, simIncludeGravBody

    use_j2, use_drag, corotating = CASES[case]
    earth = earth_constants(sc.get('constants'))
    craft = sc['spacecraft']
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess('dyn')
    proc.addTask(sim.CreateNewTask('t', macros.sec2nano(step_s)))

    sat = spacecraft.Spacecraft()
    sat.ModelTag = 'chaser'
    sat.hub.mHub = float(craft['mass_kg'])
    sat.hub.IHubPntBc_B = np.diag([10.0, 10.0, 10.0]).tolist()
    sat.hub.r_CN_NInit = [[float(x)] for x in r0]
    sat.hub.v_CN_NInit = [[float(x)] for x in v0]

    factory = simIncludeGravBody.gravBodyFactory()
    body = factory.createCustomGravObject('earth', earth.mu_m3_s2, radEquator=earth.r_eq_m)
    body.isCentralBody = True
    tmp = tempfile.TemporaryDirectory()
    if use_j2:
        body.useSphericalHarmonicsGravityModel(_c20_file(tmp.name, earth), 2)
    factory.addBodiesTo(sat)

    keep = [factory, body, tmp]                      # SWIG objects must outlive the run
    if use_drag:
        h0, rho0, scale = atmosphere_band(sc)
        atmo = exponentialAtmosphere.ExponentialAtmosphere()
        atmo.ModelTag = 'atmosphere'
        atmo.planetRadius = earth.r_eq_m
        atmo.baseDensity = rho0 * np.exp(h0 / scale)
        atmo.scaleHeight = scale
        atmo.addSpacecraftToModel(sat.scStateOutMsg)
        drag = dragDynamicEffector.DragDynamicEffector()
        drag.ModelTag = 'drag'
        drag.coreParams.dragCoeff = float(craft['drag_coefficient'])
        drag.coreParams.projectedArea = float(craft['area_m2'])
        drag.atmoDensInMsg.subscribeTo(atmo.envOutMsgs[0])
        keep += [atmo, drag]
        if corotating:
            from Basilisk.simulation import zeroWindModel
            wind = zeroWindModel.ZeroWindModel()
            wind.ModelTag = 'wind'
            wind.addSpacecraftToModel(sat.scStateOutMsg)
            planet = messaging.SpicePlanetStateMsg().write(messaging.SpicePlanetStateMsgPayload())
            wind.planetPosInMsg.subscribeTo(planet)
            wind.setPlanetOmega_N(np.array([0.0, 0.0, earth.omega_rad_s]))
            drag.windVelInMsg.subscribeTo(wind.envOutMsgs[0])
            sim.AddModelToTask('t', wind, 110)
            keep += [wind, planet]
        sat.addDynamicEffector(drag)
        # environment first (from the state at the start of the step), then drag reads it,
        # then the spacecraft integrates over the step
        sim.AddModelToTask('t', atmo, 100)
        sim.AddModelToTask('t', drag, 90)
    sim.AddModelToTask('t', sat, 50)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(duration_s))
    t0 = time.perf_counter()
    sim.ExecuteSimulation()
    wall = time.perf_counter() - t0
    state = sat.scStateOutMsg.read()
    del keep
    return np.array(state.r_BN_N), np.array(state.v_BN_N), wall, int(round(duration_s / step_s))


def compare(case, duration_s=DAY_S, step_s=1.0, sc=None):
    """Dict with both end states, |dr| [m], |dv| [m/s] and the wall times of one case."""
    sc = sc or base_scenario()
    r0, v0 = initial_chaser_state(sc)
    r_o, v_o, w_o, n = propagate_ours(sc, case, r0, v0, duration_s, step_s)
    r_b, v_b, w_b, _ = propagate_basilisk(sc, case, r0, v0, duration_s, step_s)
    return {'case': case, 'dr_m': float(np.linalg.norm(r_o - r_b)),
            'dv_m_s': float(np.linalg.norm(v_o - v_b)), 'steps': n,
            'wall_ours_s': w_o, 'wall_bsk_s': w_b, 'r_ours': r_o, 'r_bsk': r_b,
            'drift_m': float(np.linalg.norm(r_o - r0))}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=DAY_S, help='[s]')
    ap.add_argument('--step', type=float, default=1.0, help='RK4 step on both sides [s]')
    ap.add_argument('--cases', nargs='*', default=list(CASES), choices=list(CASES))
    a = ap.parse_args()
    import Basilisk
    sc = base_scenario()
    h0, rho0, scale = atmosphere_band(sc)
    print(f'# LEO fidelity vs Basilisk {getattr(Basilisk, "__version__", "?")}: '
          f'{platform.node()} {platform.processor() or platform.machine()}, '
          f'{os.cpu_count()} cpu, load {os.getloadavg()[0]:.2f}')
    print(f'# {sc["orbit"]["altitude_m"] / 1e3:.0f} km, i = {sc["orbit"]["inclination_deg"]} deg, '
          f'{a.duration:.0f} s at {a.step:g} s RK4 steps; atmosphere single band '
          f'h0 = {h0 / 1e3:.0f} km, rho0 = {rho0:.4g} kg/m^3, H = {scale / 1e3:.3f} km')
    print()
    print(f'| case               | |dr| after {a.duration / 3600:.0f} h [m] | |dv| [m/s]  | '
          f'ours [s] | Basilisk [s] |')
    print('|--------------------|---------------------|-------------|----------|--------------|')
    for case in a.cases:
        c = compare(case, a.duration, a.step, sc)
        print(f'| {case:<18} | {c["dr_m"]:19.3e} | {c["dv_m_s"]:11.3e} | '
              f'{c["wall_ours_s"]:8.3f} | {c["wall_bsk_s"]:12.3f} |', flush=True)
    print('\nRequirement: |dr| <= 1 m after one day.')


if __name__ == '__main__':
    main()
