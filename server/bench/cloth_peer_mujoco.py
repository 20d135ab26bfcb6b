"""Peer timing for docs/cloth.md: MuJoCo simulating the same 66-particle, 108-triangle skirt
(a flexcomp with edge-length equality constraints, the waist pinned) around the same body
capsules, 3 steps per 1/30 s frame, on this machine.  Optional: needs `pip install mujoco`
in the venv (not in requirements.txt).

    .venv/bin/python server/bench/cloth_peer_mujoco.py
    (or a throwaway venv: python3 -m venv /tmp/mj && /tmp/mj/bin/pip install mujoco numpy &&
     PYTHONPATH=clients/python /tmp/mj/bin/python server/bench/cloth_peer_mujoco.py)
"""

import sys
import time

import numpy as np

try:
    import mujoco
except ImportError:
    sys.exit("mujoco is not installed in this environment (pip install mujoco)")

from kinedyn import core


def skirt_xml(skirt, sim):
    x = np.asarray(sim.positions)
    faces = np.asarray(skirt.faces)
    pinned = [a[0] for a in skirt.attachments]
    capsules = "\n".join(
        f'<geom type="capsule" fromto="{" ".join(map(str, p0))} {" ".join(map(str, p1))}" size="{r}"/>'
        for p0, p1, r, _segment, collided in sim.capsules
        if collided
    )
    points = " ".join(f"{v:.5f}" for v in x.ravel())
    elements = " ".join(str(i) for i in faces.ravel())
    mass = float(sum(skirt.masses))
    return f"""
<mujoco>
  <option timestep="{1 / 90}" integrator="implicitfast"/>
  <worldbody>
    {capsules}
    <flexcomp name="skirt" type="direct" dim="2" point="{points}" element="{elements}"
              radius="0.005" mass="{mass}">
      <edge equality="true"/>
      <contact selfcollide="none"/>
      <pin id="{" ".join(map(str, pinned))}"/>
    </flexcomp>
  </worldbody>
</mujoco>"""


def main():
    body = core.Model.default()
    skirt = core.ClothModel.skirt(body)
    sim = core.ClothSim(skirt, body, core.BodyState(body))
    model = mujoco.MjModel.from_xml_string(skirt_xml(skirt, sim))
    data = mujoco.MjData(model)
    for _ in range(90):  # settle
        mujoco.mj_step(model, data)
    frames, times = 300, []
    for _ in range(frames):
        t0 = time.thread_time()
        for _ in range(3):
            mujoco.mj_step(model, data)
        times.append(time.thread_time() - t0)
    times = np.array(times) * 1e3
    print(
        f"mujoco {mujoco.__version__} flexcomp skirt: {model.nflexvert} vertices, "
        f"{model.nflexelem} triangles, 3 steps per frame: median {np.median(times):.3f} ms, "
        f"mean {times.mean():.3f} ms per 1/30 s frame (thread CPU time)"
    )
    # Ours in the same run, same mesh and body: the whole frame (3 substeps, collision,
    # smoothing, tessellation), timed inside the core (thread CPU time).
    standing = core.BodyState(body)
    for _ in range(30):
        sim.step(standing)
    ours = []
    for _ in range(frames):
        sim.step(standing)
        ours.append(sim.last_timings["total_ms"])
    ours = np.array(ours)
    print(
        f"kinedyn skirt, same run: {skirt.particle_count} particles, whole frame: median "
        f"{np.median(ours):.3f} ms, mean {ours.mean():.3f} ms per 1/30 s frame (thread CPU time)"
    )


if __name__ == "__main__":
    main()
