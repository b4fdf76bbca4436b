"""Print (as JSON) what the built scene holds: grain mass, inertia, axes and a torque response.

    /usr/bin/python3 yade_scripts/inspect_scene.py --f 0.5 --alpha 25 [--config FILE]

Used by the tests: the clump must carry the true spheroid's mass and inertia on
correctly ordered axes. The torque probe lifts the grain clear of the bed, turns
gravity off, applies a torque T about z for n steps and reports the angular
velocity reached, to compare with T n dt / I_z (YADE-NOTES: with rotations
blocked, NewtonIntegrator divides the global torque by a *local* inertia
component, so a swapped axis shows up here).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

os.environ["OMP_NUM_THREADS"] = "1"
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

from yade_scripts.settings import load_config  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--f", type=float, required=True)
    p.add_argument("--alpha", type=float, default=0.0)
    p.add_argument("--config")
    p.add_argument("--steps", type=int, default=200)
    args = p.parse_args(argv)
    model, dem = load_config(args.config)
    from yade_scripts.dem import ThresholdCase

    case = ThresholdCase(args.f, args.alpha, 1.0, model, dem).build()
    O, V3 = case.O, case.Vector3
    body = O.bodies[case.grain_id]
    st = body.state
    members = []
    if body.isClump:
        for mid in body.shape.members:
            m = O.bodies[mid]
            rel = m.state.pos - st.pos
            members.append({"radius": m.shape.radius, "along": rel.dot(st.ori * V3(1, 0, 0)),
                            "across": rel.dot(st.ori * V3(0, 1, 0))})
    out = {
        "is_clump": bool(body.isClump),
        "mass": st.mass,
        "inertia_local": list(st.inertia),
        "major_axis_global": list(st.ori * V3(1, 0, 0)),
        "local_z_global": list(st.ori * V3(0, 0, 1)),
        "inclination_deg": math.degrees(case.inclination()),
        "pos": list(st.pos),
        "members": members,
        "blocked": st.blockedDOFs,
        "dt": case.dt,
        "dt_crit": case.dt_crit,
    }
    # torque probe, clear of the bed and without gravity
    st.pos = st.pos + V3(0, 10 * case.a, 0)
    for mid in (body.shape.members if body.isClump else []):
        O.bodies[mid].state.pos = O.bodies[mid].state.pos + V3(0, 10 * case.a, 0)
    O.engines[-1].gravity = V3(0, 0, 0)
    O.engines[-1].damping = 0.0
    torque = 1e-3 * case.weight * case.a
    O.forces.setPermT(case.grain_id, V3(0, 0, torque))
    O.run(args.steps, True)
    out["torque_probe"] = {"torque": torque, "steps": args.steps, "dt": O.dt,
                           "ang_vel_z": O.bodies[case.grain_id].state.angVel[2]}
    json.dump(out, sys.stdout, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
