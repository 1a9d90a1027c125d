"""The hand's contact settings against notebooks 02 and 03, measured on scripted grasps (issue 11; notebook 05
runs a smaller version of the same measurement).

    .venv/bin/python benchmarks/contact_settings.py [--episodes 20] [--hold 1.0]

1. Contact bits: the hand's (taxels 1/1, links 2/0, object 1/3, table 3/3) against notebook 02's (taxels 2/0,
   links 1/1, object 1/3, table 1/1), rewritten in each object's compiled model. Geom pairs that pass MuJoCo's
   filters; per policy (oracle, trust the estimate): success, contacts per step, env speed, the episodes in which
   a pad touches a pad, a link a link, a pad the table, and the episodes that end in the same state to the bit.
2. Friction cone and impratio: (pyramidal, 1) = the hand, (elliptic, 10) = notebook 03, (elliptic, 1), (pyramidal,
   10), through ``HandConfig(cone=..., impratio=...)``. Per object: the oracle's success, the object's motion in the
   hand over the lift, the taxels' share of the grip at the end; then ``--hold`` seconds more with the last targets
   (the object's further motion in the hand, the taxels' share, whether it is still up); the trusting grasp's
   success on the same seeds; env speed.

Seeds: object i (in ``OBJECT_NAMES`` order) uses 7_000_000 + 1000 i + k, k < episodes (not the sections' seeds nor
the test seeds). Settings run side by side, episode by episode; a speed is the median over paired episodes of the
default's CPU time per step over this one's (process time, so a busy neighbour does not count). Prints Markdown.
"""
import argparse
import itertools
import time

import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.touch.contacts import affinity_allows, contact_forces
from tactile_tutorial.grasp.hand import geom_class
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.grasp.rollout import rollout

BITS = {"hand": {"taxel": (1, 1), "link": (2, 0), "object": (1, 3), "table": (3, 3)},
        "notebook 02": {"taxel": (2, 0), "link": (1, 1), "object": (1, 3), "table": (1, 1)}}
CONES = {"pyramidal, 1": ("pyramidal", 1.0), "elliptic, 10": ("elliptic", 10.0), "elliptic, 1": ("elliptic", 1.0),
         "pyramidal, 10": ("pyramidal", 10.0)}
POLICIES = {"oracle": oracle_policy, "trust": planned_pose_policy}



def set_bits(model, scheme):
    """Rewrite a compiled model's masks, and each body's OR of its geoms' masks (MuJoCo's broadphase reads it)."""
    for g in range(model.ngeom):
        if geom_class(model, g) in scheme:
            model.geom_contype[g], model.geom_conaffinity[g] = scheme[geom_class(model, g)]
    for body in range(model.nbody):
        mine = model.geom_bodyid == body
        model.body_contype[body] = np.bitwise_or.reduce(model.geom_contype[mine], initial=0)
        model.body_conaffinity[body] = np.bitwise_or.reduce(model.geom_conaffinity[mine], initial=0)


def candidate_pairs(model):
    """Geom pairs past MuJoCo's filters (not one welded body, not parent and child, bits allow), by class pair."""
    weld = model.body_weldid[model.geom_bodyid]
    weld_parent = model.body_weldid[model.body_parentid[weld]]
    counts = {}
    for g1, g2 in itertools.combinations(range(model.ngeom), 2):
        w1, w2 = weld[g1], weld[g2]
        if w1 == w2 or (w1 and w2 and (w1 == weld_parent[g2] or w2 == weld_parent[g1])):
            continue
        if affinity_allows(int(model.geom_contype[g1]), int(model.geom_conaffinity[g1]), int(model.geom_contype[g2]),
                           int(model.geom_conaffinity[g2])):
            key = "-".join(sorted((geom_class(model, g1), geom_class(model, g2))))
            counts[key] = counts.get(key, 0) + 1
    return counts


def seeds(index, episodes):
    return range(7_000_000 + 1000 * index, 7_000_000 + 1000 * index + episodes)


def timed(env, policy, seed, options):
    """One rollout and its CPU seconds per step (process time: other work on the machine does not count)."""
    start = time.process_time()
    out = rollout(env, policy, seed, options)
    return out, (time.process_time() - start) / out["steps"]


def census_policy(policy, seen):
    def counted(obs, env):
        m, d = env.model, env.data
        pairs = {"-".join(sorted((geom_class(m, c.geom1), geom_class(m, c.geom2)))) for c in d.contact[:d.ncon]}
        for p in pairs:
            seen[p] = seen.get(p, 0) + 1
        seen["contacts"] = seen.get("contacts", 0) + d.ncon
        if "taxel-taxel" in pairs:
            seen["phantom N"] = max([seen.get("phantom N", 0.0)] + [
                cf.normal for cf in contact_forces(m, d) if "_taxel_" in cf.geom1 and "_taxel_" in cf.geom2])
        return policy(obs, env)
    return counted


def bits_experiment(episodes):
    envs = {name: TactileGraspEnv(object="all") for name in BITS}
    for name, env in envs.items():
        for o in OBJECT_NAMES:
            env.reset(seed=0, options={"object": o})
            set_bits(env.model, BITS[name])
    print("## Contact bits\n")
    for name, env in envs.items():
        counts = candidate_pairs(env.model)
        print(f"- {name}: {sum(counts.values())} geom pairs pass MuJoCo's filters ("
              + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + ")")
    print(f"\n{episodes} episodes per object, policy and scheme.\n")
    print("| policy | bits | success | contacts/step | speed | episodes with pad-pad / link-link / pad-table "
          "contact | strongest pad-pad force (N) | same final state |")
    print("|---|---|---|---|---|---|---|---|")
    for policy_name, policy in POLICIES.items():
        runs = {name: [] for name in BITS}
        for i, o in enumerate(OBJECT_NAMES):
            for seed in seeds(i, episodes):
                for name, env in envs.items():
                    seen = {}
                    out, per_step = timed(env, census_policy(policy, seen), seed, {"object": o})
                    runs[name].append((out["info"]["is_success"], seen, per_step, out["steps"], env.data.qpos.copy()))
        same = sum(np.array_equal(a[4], b[4]) for a, b in zip(runs["hand"], runs["notebook 02"]))
        for name, rs in runs.items():
            speed = np.median([a[2] / b[2] for a, b in zip(runs["hand"], rs)])
            with_pair = " / ".join(str(sum(p in r[1] for r in rs)) for p in ("taxel-taxel", "link-link", "table-taxel"))
            contacts = sum(r[1]["contacts"] for r in rs) / sum(r[3] for r in rs)
            phantom = max(r[1].get("phantom N", 0.0) for r in rs)
            print(f"| {policy_name} | {name} | {np.mean([r[0] for r in rs]):.3f} | {contacts:.1f} | {speed:.2f} | "
                  f"{with_pair} of {len(rs)} | {phantom:.1f} | {same} of {len(rs)} |")


def in_hand(env):
    return env.physics.object_position() - env.physics.wrist_pose()[:3]


def taxel_share(env):
    by = {"taxel": 0.0, "link": 0.0}
    for cf in contact_forces(env.model, env.data):
        if "object_geom" in (cf.geom1, cf.geom2):
            kind = geom_class(env.model, env.model.geom(cf.geom2 if cf.geom1 == "object_geom" else cf.geom1).id)
            by[kind] = by.get(kind, 0.0) + cf.normal
    return by["taxel"] / max(by["taxel"] + by["link"], 1e-9)


def lift_logger(policy, log):
    def logged(obs, env):
        if env.phase == "lift" and "lift" not in log:
            log["lift"] = in_hand(env)
        return policy(obs, env)
    return logged


def cone_experiment(episodes, hold):
    envs = {k: TactileGraspEnv(object="all", hand={"cone": c, "impratio": r}) for k, (c, r) in CONES.items()}
    rows = {k: {o: [] for o in OBJECT_NAMES} for k in CONES}
    for i, o in enumerate(OBJECT_NAMES):
        for seed in seeds(i, episodes):
            for k, env in envs.items():
                log = {}
                out, per_step = timed(env, lift_logger(oracle_policy, log), seed, {"object": o})
                end = in_hand(env)
                row = dict(success=out["info"]["is_success"], slip=np.linalg.norm(end - log["lift"]),
                           rise=(end - log["lift"])[2], share=taxel_share(env), per_step=per_step)
                env.physics.step(int(round(hold / env.model.opt.timestep)))   # the last targets, held
                row.update(hold_slip=np.linalg.norm(in_hand(env) - end), hold_share=taxel_share(env),
                           held=env.object_height() >= env.success_height)
                trust, trust_per_step = timed(env, planned_pose_policy, seed, {"object": o})
                row.update(trust=trust["info"]["is_success"], trust_per_step=trust_per_step)
                rows[k][o].append(row)
    print(f"\n## Friction cone and impratio\n\n{episodes} episodes per object and setting; oracle unless said; "
          f"slips are medians (mm), shares medians of the taxels' part of the normal force the hand exerts on the "
          f"object; the hold is {hold:g} s with the last targets.\n")
    quantities = [("oracle success", "success", np.mean, 1, ".3f"), ("slip over the lift (mm)", "slip", np.median, 1e3, ".2f"),
                  ("of which upwards (mm)", "rise", np.median, 1e3, ".2f"),
                  ("taxels' share at the end", "share", np.median, 1, ".2f"),
                  (f"further slip over the {hold:g} s hold (mm)", "hold_slip", np.median, 1e3, ".2f"),
                  ("taxels' share after the hold", "hold_share", np.median, 1, ".2f"),
                  ("still up after the hold", "held", np.mean, 1, ".3f"),
                  ("trust the estimate: success", "trust", np.mean, 1, ".3f")]
    print("| quantity | cone, impratio | " + " | ".join(OBJECT_NAMES) + " |")
    print("|---|---|" + "---|" * len(OBJECT_NAMES))
    for title, key, reduce, scale, fmt in quantities:
        for k in CONES:
            cells = " | ".join(format(reduce([r[key] for r in rows[k][o]]) * scale, fmt) for o in OBJECT_NAMES)
            print(f"| {title} | {k} | {cells} |")
    print("\n| cone, impratio | speed (oracle episodes) | speed (trusting episodes) |\n|---|---|---|")
    for k in CONES:
        pairs = [(a, b) for o in OBJECT_NAMES for a, b in zip(rows["pyramidal, 1"][o], rows[k][o])]
        print(f"| {k} | {np.median([a['per_step'] / b['per_step'] for a, b in pairs]):.2f} | "
              f"{np.median([a['trust_per_step'] / b['trust_per_step'] for a, b in pairs]):.2f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=20, help="episodes per object (default 20)")
    parser.add_argument("--hold", type=float, default=1.0, help="seconds held after the lift (default 1)")
    args = parser.parse_args()
    if args.episodes < 1 or not args.hold >= 0:
        parser.error("--episodes must be >= 1 and --hold >= 0")
    start = time.perf_counter()
    bits_experiment(args.episodes)
    cone_experiment(args.episodes, args.hold)
    print(f"\n({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
