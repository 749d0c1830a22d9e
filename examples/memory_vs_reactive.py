"""Memory versus reactive imitation on the paper's impersistence example (Fig. 6 right).

The humanoid's left arm draws a loop; the upper-torso imitator may move each joint only
0.005 rad per step. Reactive imitation (the paper's) chases the demonstrator's current pose,
never catches it, and cuts the loop short. A subgoal memory (the fix the paper proposes in
Sec. VII) stores the induced targets and pursues them in order: it draws the whole loop, later.

Run:  python examples/memory_vs_reactive.py [--out DIR] [--granularity every|keypoints|end]

It should show (kinematic world, paper controller):
  path fidelity (discrete Frechet, m): reactive ~0.39, memory ~0.02 (less than half: holds)
  subgoals reached: reactive 8/101, memory 101/101
  left-hand tip path: demonstrated ~3.22 m, reactive ~1.09 m, memory ~3.29 m
  time: reactive 282 steps, memory 863 steps (+581 steps, +29 s simulated at 0.05 s/step)
"""

from __future__ import annotations

import argparse

from bodymap.compare import compare_scenario
from bodymap.run.options import RunOptions
from bodymap.subgoals import SubgoalMemory


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None, help="also write the comparison folder here")
    p.add_argument("--granularity", default="every", choices=("every", "keypoints", "end"))
    p.add_argument("--reach-tol", type=float, default=0.02, help="[rad, induced L1]")
    args = p.parse_args(argv)

    memory = SubgoalMemory(args.granularity, reach_tol=args.reach_tol)
    cmp = compare_scenario("fig6-impersistence", RunOptions(), memory, log=None)
    s = cmp.summary
    r, m = s["reactive"], s["memory"]
    print(f"scenario {s['scenario']}: rate cap {s['controller']['rate_limit']} rad/step, "
          f"memory granularity {args.granularity}, reach_tol {args.reach_tol} rad")
    print(f"path fidelity (discrete Frechet, m): reactive {r['path_fidelity_m']:.3f}, "
          f"memory {m['path_fidelity_m']:.3f} "
          f"(memory/reactive = {s['path_fidelity_ratio_memory_over_reactive']:.2f}; "
          f"{'holds' if m['path_fidelity_m'] <= 0.5 * r['path_fidelity_m'] else 'fails'}: "
          "memory <= half the reactive)")
    print(f"subgoals reached: reactive {r['subgoals']['reached']}/{r['subgoals']['of']}, "
          f"memory {m['subgoals']['reached']}/{m['subgoals']['of']}")
    lw_r, lw_m = r["tip_path_length_m"]["LW"], m["tip_path_length_m"]["LW"]
    print(f"left-hand tip path: demonstrated {lw_r['demonstrator']:.2f} m, reactive "
          f"{lw_r['imitator']:.2f} m, memory {lw_m['imitator']:.2f} m")
    x = s["memory_minus_reactive"]
    print(f"time: reactive {r['steps']} steps, memory {m['steps']} steps "
          f"({x['steps']:+d} steps, {x['time_s']:+.2f} s simulated, {x['wall_time_s']:+.3f} s wall)")
    print("final relative-state metric: reactive "
          f"{r['final_metrics']['relative_state']:.2e}, memory "
          f"{m['final_metrics']['relative_state']:.2e} rad")
    if args.out:
        print(f"written: {cmp.write(args.out)}")
    return s


if __name__ == "__main__":
    main()
