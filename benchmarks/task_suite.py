"""A procedural task suite: task graphs written the way a new user would write them, drawn at
random from templates, the catalogue and the reachable workspace, then run.

Run: ``.venv/bin/python -m benchmarks.task_suite [--instances 50] [--episodes 2] [--suite-seeds 0 1]
[--templates pick_place stack2 ...] [--policies oracle skills] [--shard K/N]``. With
``--shard K/N``, N processes (one per core) each evaluate every N-th instance into the cache
beside the instance files; a last run without ``--shard`` gathers the cache and writes the
results. ``--keep-other-templates`` keeps the rows of the templates, policies and suites not
run this time from the results file as they are (each row says when it was measured), for
re-measuring one template or adding a suite.

Templates (each a chain of the shipped skills, or chains in a DAG):

- ``pick_place``: an object of the catalogue (box, cylinder, cup, leg) onto a support (a pad, a
  block, a bowl);
- ``stack2`` / ``stack3``: a box onto a bigger box, then (3) another onto it;
- ``pour_place``: pour a cup's beads into a bowl (standing in pour's area, x -0.25..-0.15 m,
  y 0.05..0.20 m), then carry the cup to a pad and stand it there;
- ``drawer_in`` / ``drawer_out``: open the drawer, put a box into it and close the drawer /
  open it and take a cup out of it onto a support (a pad, a block, or into a bowl);
- ``dag``: two objects onto two supports, two independent chains;
- ``legs``: two legs into the sockets of an upside-down table top;
- ``cabinet_out``: open a hinged cabinet's door, take the cup standing in it onto a support;
- ``faucet_fill``: open a faucet over a cup, fill it, shut the faucet, take the full cup to a pad.

Every instance draws its objects' kinds and sizes from the ranges the skills' specs train on
and its placements uniformly over the pick-and-place area (x in [-0.20, 0.15] m, y in
[-0.25, 0.25] m of the table centre; a drawer cabinet where its handle is in reach), each
object apart from the others. Its subtasks carry **no ``params``**, and ``success`` only where it
states what the task is for (the last place of a chain: ``on``, ``inside``, ``connected``): the
skills' defaults must work. It is written
as an ordinary task file, ``runs/suite/s<suite seed>/<template>/<k>.yaml``, so a failure reruns
with ``skillchain evaluate``. The instances of suite seed ``s`` are evaluated on held-out seed
stream ``s``; seed 0 and a fresh one (1) are the two reported.

Writes ``benchmarks/results/task_suite.{json,md,png}``: full success per template and policy
(95% Wilson interval over all its episodes), and per subtask kind the failures that ended
episodes.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rich.progress import Progress

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.metrics import wilson_interval
from skillchain.sim.revolute import PANEL, spout_exit, valve_box_centre

ROOT = Path(__file__).resolve().parents[1]
AREA = ((-0.20, 0.15), (-0.25, 0.25))
"""The pick-and-place area (x, y relative to the table centre, m)."""
POUR_AREA = ((-0.25, -0.15), (0.05, 0.2))
"""Where pour's bowl may stand (``skills/pour.yaml``): tipping the cup away from itself swings
the wrist out past the cup by the hand's length, so farther out the arm ends the pour stretched
straight and cannot tip back."""
JITTER = 0.01  # each object's placement range: its drawn centre ± this
GAP = 0.03  # free space between two objects' footprints (m)
_HAND = 0.07  # more room beside a tall obstacle for the hand across a pinched object (m): nearer, it
# lands on a pulled-out drawer's wall and shoves the drawer shut

Obj = dict[str, Any]


def _pickable(rng: np.random.Generator, name: str) -> Obj:
    """A box, a cup-sized cylinder, a leg-sized cylinder or a cup, sized from the skills'
    training ranges (``skills/grasp.yaml``'s variants; ``skills/pour.yaml``'s cups)."""
    kind = ("box", "cylinder", "leg", "cup")[int(rng.integers(4))]
    if kind == "box":
        size = [*rng.uniform(0.015, 0.025, 2), rng.uniform(0.015, 0.04)]
        return {"name": name, "type": "box", "size": size, "rgba": [0.8, 0.2, 0.2, 1.0]}
    if kind == "cylinder":
        return {"name": name, "type": "cylinder", "size": [rng.uniform(0.02, 0.035), rng.uniform(0.03, 0.06)]}
    if kind == "leg":
        size = [rng.uniform(0.012, 0.02), rng.uniform(0.06, 0.10)]
        return {"name": name, "type": "cylinder", "size": size, "torsional_friction": 0.03}
    return {"name": name, "type": "cup", "size": [rng.uniform(0.027, 0.034), rng.uniform(0.04, 0.05)]}


def _box(name: str, rng: np.random.Generator, half: tuple[float, float], height: tuple[float, float]) -> Obj:
    size = [*rng.uniform(*half, 2), rng.uniform(*height)]
    return {"name": name, "type": "box", "size": size, "density": 2000.0, "rgba": [0.2, 0.6, 0.3, 1.0]}


def _support(rng: np.random.Generator, name: str) -> Obj:
    """A pad, a block or a bowl."""
    kind = int(rng.integers(3))
    if kind == 0:
        return _box(name, rng, (0.04, 0.06), (0.005, 0.01))
    if kind == 1:
        return _box(name, rng, (0.035, 0.05), (0.015, 0.03))
    size = [rng.uniform(0.075, 0.09), rng.uniform(0.025, 0.035)]
    return {"name": name, "type": "bowl", "size": size, "density": 1500.0, "rgba": [0.3, 0.45, 0.8, 1.0]}


def _radius(obj: Obj) -> float:
    s = obj["size"]
    return float(np.hypot(s[0], s[1])) if obj["type"] in ("box", "table_top") else float(s[0])


def _place(
    rng: np.random.Generator,
    objects: list[Obj],
    taken: list[tuple[float, float, float]],
    inset: tuple[float, float] = (0.0, 0.0),
    margin: float = 0.0,
    area: tuple[tuple[float, float], tuple[float, float]] = AREA,
) -> None:
    """Gives each of ``objects`` a placement in ``area`` (shrunk by ``inset`` on each side),
    clear of ``taken`` (by ``margin`` more) and each other (rejection sampling)."""
    (x0, x1), (y0, y1) = area
    for obj in objects:
        r = _radius(obj) + JITTER
        for _ in range(1000):
            x, y = rng.uniform(x0 + inset[0], x1 - inset[0]), rng.uniform(y0 + inset[1], y1 - inset[1])
            if all(np.hypot(x - a, y - b) >= r + q + GAP + margin for a, b, q in taken):
                break
        else:
            raise RuntimeError("no room left in the area")  # the templates leave plenty
        taken.append((x, y, r))
        obj["placement"] = {"x": [x - JITTER, x + JITTER], "y": [y - JITTER, y + JITTER]}


def _chain(
    obj: str, to: str, after: list[str] | None = None, outcome: dict[str, Any] | None = None
) -> list[dict[str, Any]]:
    """reach, grasp, lift, carry and place ``obj`` onto ``to``, in order, no params; the
    place's ``success`` is ``outcome`` (what the task is for), if given."""
    steps = [
        ("reach", {"target": obj}),
        ("grasp", {"object": obj}),
        ("lift", {"object": obj}),
        ("carry", {"object": obj, "to": to}),
        ("place", {"object": obj, "on": to}),
    ]
    out, prev = [], list(after or [])
    for skill, bind in steps:
        sid = f"{skill}_{obj}"
        out.append({"id": sid, "skill": skill, "bind": bind, **({"after": prev} if prev else {})})
        prev = [sid]
    if outcome is not None:
        out[-1]["success"] = outcome
    return out


def _on(obj: Obj, support: Obj) -> dict[str, Any]:
    """The outcome that ``obj`` stands on ``support`` (inside it, for a bowl)."""
    if support["type"] == "bowl":
        return {"type": "inside", "object": obj["name"], "container": support["name"]}
    return {"type": "on", "object": obj["name"], "support": support["name"]}


Built = tuple[list[Obj], list[dict[str, Any]], dict[str, Any]]
"""Objects, subtasks, and extra scene keys (particles, connections)."""


def pick_place(rng: np.random.Generator) -> Built:
    item, pad = _pickable(rng, "item"), _support(rng, "target")
    _place(rng, [pad, item], [])
    return [item, pad], _chain("item", "target", outcome=_on(item, pad)), {}


def _stack(rng: np.random.Generator, n: int) -> Built:
    base = _box("base", rng, (0.035, 0.045), (0.015, 0.025))
    boxes = [_box(f"box{k}", rng, (0.015, 0.025), (0.015, 0.025)) for k in range(n - 1)]
    for b in boxes:
        b["density"] = 500.0
        b["rgba"] = [0.8, 0.2, 0.2, 1.0]
    _place(rng, [base, *boxes], [])
    subtasks: list[dict[str, Any]] = []
    under, after = base, None
    for b in boxes:
        subtasks += _chain(b["name"], under["name"], after, _on(b, under))
        after, under = [subtasks[-1]["id"]], b
    return [base, *boxes], subtasks, {}


def stack2(rng: np.random.Generator) -> Built:
    return _stack(rng, 2)


def stack3(rng: np.random.Generator) -> Built:
    return _stack(rng, 3)


def pour_place(rng: np.random.Generator) -> Built:
    cup: Obj = {"name": "cup", "type": "cup", "size": [rng.uniform(0.027, 0.034), rng.uniform(0.04, 0.05)]}
    cup["density"] = 450.0
    bowl: Obj = {
        "name": "bowl",
        "type": "bowl",
        "size": [rng.uniform(0.075, 0.09), rng.uniform(0.025, 0.035)],
    }
    bowl["density"] = 1500.0
    pad = _box("pad", rng, (0.04, 0.06), (0.005, 0.01))
    taken: list[tuple[float, float, float]] = []
    _place(rng, [bowl], taken, area=POUR_AREA)
    _place(rng, [pad, cup], taken)
    chain = _chain("cup", "bowl")[:4]  # reach, grasp, lift, carry over the bowl
    chain.append(
        {
            "id": "pour_cup",
            "skill": "pour",
            "bind": {"container": "cup", "into": "bowl"},
            "after": ["carry_cup"],
        }
    )
    chain.append(
        {
            "id": "carry_to_pad",
            "skill": "carry",
            "bind": {"object": "cup", "to": "pad"},
            "after": ["pour_cup"],
        }
    )
    chain.append(
        {
            "id": "place_cup",
            "skill": "place",
            "bind": {"object": "cup", "on": "pad"},
            "after": ["carry_to_pad"],
        }
    )
    particles = {
        "particles": [
            {
                "name": "beads",
                "inside": "cup",
                "count": 10,
                "radius": 0.005,
                "density": 2500.0,
                "friction": 0.2,
            }
        ]
    }
    chain[-1]["success"] = _on(cup, pad)
    return [cup, bowl, pad], chain, particles


def _cabinet(rng: np.random.Generator, taken: list[tuple[float, float, float]]) -> Obj:
    """The kitchen's cabinet, where its handle and its open drawer are in reach."""
    # Off the centre line, so that an object fits beside the pulled-out drawer.
    x, y = rng.uniform(0.06, 0.12), rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.15)
    # The carcass, and the drawer pulled out 15-20 cm in front of it (22 cm wide).
    taken.append((x, y, 0.17))
    taken.extend((x - d, y, 0.11) for d in (0.16, 0.24))
    return {
        "name": "cabinet",
        "type": "drawer_cabinet",
        "size": [0.12, 0.12, 0.07],
        "drawer_travel": 0.2,
        "rgba": [0.55, 0.4, 0.3, 1.0],
        "placement": {"x": [x - JITTER, x + JITTER], "y": [y - JITTER, y + JITTER]},
    }


def _open() -> dict[str, Any]:
    return {"id": "open_drawer", "skill": "open", "bind": {"articulated": "cabinet"}}


def drawer_in(rng: np.random.Generator) -> Built:
    taken: list[tuple[float, float, float]] = []
    cabinet = _cabinet(rng, taken)
    box = _box("box", rng, (0.015, 0.025), (0.015, 0.03))
    box["density"], box["rgba"] = 500.0, [0.8, 0.2, 0.2, 1.0]
    _place(rng, [box], taken, margin=_HAND)
    inside = {"type": "inside", "object": "box", "container": "cabinet"}
    chain = _chain("box", "cabinet/inside", ["open_drawer"], inside)
    shut = {"type": "not", "of": {"type": "joint_above", "joint": "cabinet/drawer", "value": 0.01}}
    close = {
        "id": "close_drawer",
        "skill": "close",
        "bind": {"articulated": "cabinet"},
        "after": [chain[-1]["id"]],
        "success": {"type": "all_of", "of": [inside, shut]},
    }
    return [cabinet, box], [_open(), *chain, close], {}


def drawer_out(rng: np.random.Generator) -> Built:
    taken: list[tuple[float, float, float]] = []
    cabinet = _cabinet(rng, taken)
    cup = {
        "name": "cup",
        "type": "cup",
        # At most 9 cm tall: 9.4 cm stands under the cabinet's top (skillchain validate says so).
        "size": [rng.uniform(0.027, 0.034), rng.uniform(0.04, 0.045)],
        "density": 450.0,
    }
    # In the front half of the drawer, as in the kitchen: reachable once it is pulled out.
    cup["placement"] = {"inside": "cabinet", "x": [-0.075, -0.06], "y": [-0.02, 0.02]}
    target = _support(rng, "target")  # a pad, a block or a bowl
    _place(rng, [target], taken)
    chain = _chain("cup", "target", ["open_drawer"], _on(cup, target))
    return [cabinet, cup, target], [_open(), *chain], {}


def dag(rng: np.random.Generator) -> Built:
    a, b = _pickable(rng, "item_a"), _pickable(rng, "item_b")
    sa, sb = _support(rng, "target_a"), _support(rng, "target_b")
    _place(rng, [sa, sb, a, b], [])
    subtasks = _chain("item_a", "target_a", outcome=_on(a, sa)) + _chain(
        "item_b", "target_b", outcome=_on(b, sb)
    )
    return [a, b, sa, sb], subtasks, {}


def legs(rng: np.random.Generator) -> Built:
    top: Obj = {
        "name": "top",
        "type": "table_top",
        "size": [rng.uniform(0.14, 0.17), rng.uniform(0.11, 0.13), 0.012],
        "density": 800.0,
        "socket_radius": 0.032,
        "socket_inset": 0.05,
        "rgba": [0.75, 0.6, 0.4, 1.0],
    }
    pair: list[Obj] = [
        {
            "name": f"leg{k}",
            "type": "cylinder",
            "size": [rng.uniform(0.013, 0.017), rng.uniform(0.06, 0.08)],
            "density": 600.0,
            "torsional_friction": 0.03,
            "rgba": [0.8, 0.65, 0.45, 1.0],
        }
        for k in range(2)
    ]
    taken: list[tuple[float, float, float]] = []
    # The top's centre is drawn where its sockets stay in the area too.
    _place(rng, [top], taken, inset=(top["size"][0] - 0.05, top["size"][1] - 0.05))
    _place(rng, pair, taken)
    sockets = rng.choice(4, size=2, replace=False).tolist()
    subtasks: list[dict[str, Any]] = []
    connections = []
    for leg, k in zip(pair, sockets, strict=True):
        subtasks += _chain(
            leg["name"], f"top/socket{k}", outcome={"type": "connected", "a": leg["name"], "b": "top"}
        )
        connections.append({"part": leg["name"], "to": "top", "socket": k, "min_cos": 0.94})
    return [top, *pair], subtasks, {"connections": connections}


def cabinet_out(rng: np.random.Generator) -> Built:
    """Open a hinged cabinet's door, take the cup standing in it onto a support."""
    hx, hy, hz = rng.uniform(0.09, 0.11), rng.uniform(0.11, 0.13), rng.uniform(0.05, 0.065)
    # In open_hinge's area (x 0.10-0.20 m), turned little: doors train within ±0.3 rad.
    x, y = rng.uniform(0.11, 0.16), rng.choice([-1.0, 1.0]) * rng.uniform(0.08, 0.2)
    cabinet: Obj = {
        "name": "cabinet",
        "type": "hinged_cabinet",
        "size": [hx, hy, hz],
        "rgba": [0.55, 0.4, 0.3, 1.0],
        "placement": {"x": [x - JITTER, x + JITTER], "y": [y - JITTER, y + JITTER], "yaw": [-0.1, 0.1]},
    }
    # The carcass, and the open door: 2·hy long from the front-left corner towards the robot.
    taken = [(x, y, float(np.hypot(hx, hy)))]
    taken.extend((x - hx - d, y - hy, 0.07) for d in (0.06, 0.14, 0.22))
    # As tall as fits under the flap (the cabinet's headroom, less 3 mm), as in the kitchen.
    tallest = hz - PANEL - 0.003
    cup: Obj = {
        "name": "cup",
        "type": "cup",
        "size": [rng.uniform(0.027, 0.033), rng.uniform(0.04, min(0.045, tallest))],
        "density": 450.0,
        # In the front part, towards the door's free side: uncovered once the door is open.
        "placement": {"inside": "cabinet", "x": [-0.005, 0.005], "y": [0.025, 0.035], "yaw": [0.0, 0.3927]},
    }
    target = _support(rng, "target")
    _place(rng, [target], taken)
    door = {"id": "open_door", "skill": "open_hinge", "bind": {"articulated": "cabinet"}}
    return [cabinet, cup, target], [door, *_chain("cup", "target", ["open_door"], _on(cup, target))], {}


def faucet_fill(rng: np.random.Generator) -> Built:
    """Open a faucet over a cup, fill the cup, shut the faucet, take the full cup to a pad."""
    hx, hz = 0.03, rng.uniform(0.24, 0.29)
    # In open_hinge's faucet area (x 0.19-0.26 m, y -0.30..-0.12 m), unturned.
    x, y = rng.uniform(0.2, 0.25), rng.uniform(-0.28, -0.14)
    faucet: Obj = {
        "name": "faucet",
        "type": "faucet",
        "size": [hx, hx, hz],
        "rgba": [0.7, 0.72, 0.75, 1.0],
        "placement": {"x": [x, x], "y": [y, y]},
    }
    bx, by = valve_box_centre((hx, hx, hz))
    cx = x + float(spout_exit((hx, hx, hz), 0.16)[0])  # under the spout's outlet
    cup: Obj = {
        "name": "cup",
        "type": "cup",
        "size": [rng.uniform(0.029, 0.031), rng.uniform(0.044, 0.046)],
        "density": 450.0,
        "placement": {"x": [cx - 0.005, cx + 0.005], "y": [y - 0.005, y + 0.005]},
    }
    # The column, the valve box with its lever's sweep, and the cup.
    taken = [(x, y, 0.05), (x + bx, y + by, 0.11), (cx, y, 0.04)]
    pad = _box("pad", rng, (0.04, 0.06), (0.005, 0.01))
    _place(rng, [pad], taken, margin=_HAND)
    filled = {"type": "filled", "container": "cup", "fraction": 0.8}
    shut = {"type": "joint_below", "joint": "faucet/valve", "value": 0.1}
    outcome = {
        "type": "all_of",
        "of": [_on(cup, pad), {"type": "filled", "container": "cup", "fraction": 0.7}],
    }
    subtasks = [
        {"id": "open_faucet", "skill": "open_hinge", "bind": {"articulated": "faucet"}},
        {"id": "fill_cup", "skill": "fill", "bind": {"container": "cup"}, "after": ["open_faucet"]},
        {
            "id": "close_faucet",
            "skill": "close_hinge",
            "bind": {"articulated": "faucet"},
            "after": ["fill_cup"],
            # Shut after the filling: shut alone holds from the start.
            "success": {"type": "all_of", "of": [shut, filled]},
        },
        *_chain("cup", "pad", ["close_faucet"], outcome),
    ]
    # 1 cm balls, as many as fill the kitchen's cup (of this size) to its brim.
    water = {"name": "water", "source": "faucet", "count": 19, "radius": 0.01, "density": 1000.0}
    return [faucet, cup, pad], subtasks, {"particles": [{**water, "rate": 6.0, "open_above": 1.0}]}


TEMPLATES: dict[str, Callable[[np.random.Generator], Built]] = {
    f.__name__: f
    # New templates go last: an instance's generator is seeded by its template's index.
    for f in (
        pick_place,
        stack2,
        stack3,
        pour_place,
        drawer_in,
        drawer_out,
        dag,
        legs,
        cabinet_out,
        faucet_fill,
    )
}


def instance(template: str, suite_seed: int, k: int) -> dict[str, Any]:
    """Instance ``k`` of ``template`` in suite ``suite_seed``: task file data."""
    rng = np.random.default_rng([suite_seed, list(TEMPLATES).index(template), k])
    objects, subtasks, extra = TEMPLATES[template](rng)
    for o in objects:  # plain floats in the file
        o["size"] = [round(float(v), 4) for v in o["size"]]
        if "placement" in o:
            o["placement"] = {
                a: [round(float(v), 4) for v in r] if isinstance(r, list) else r
                for a, r in o["placement"].items()
            }
    return {
        "name": f"{template}_{k:03d}",
        "description": f"task suite {suite_seed}: {template}, instance {k}",
        "scene": {
            "sim_timestep": 0.005,
            "control_freq": 20,
            "controller": "OSC_POSE",
            "hold_upright": True,
            "robot_init_noise": 0.15,
            "objects": objects,
            **extra,
        },
        "subtasks": subtasks,
    }


def write_instance(template: str, suite_seed: int, k: int, root: Path) -> Path:
    """Writes :func:`instance` as ``root/s<seed>/<template>/<k>.yaml``; returns its path."""
    path = root / f"s{suite_seed}" / template / f"{k:03d}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    header = f"# {template} instance {k} of task suite {suite_seed} (benchmarks/task_suite.py)\n"
    path.write_text(
        header + yaml.safe_dump(instance(template, suite_seed, k), sort_keys=False, default_flow_style=None)
    )
    return path


_CODE = b"".join(f.read_bytes() for f in sorted((ROOT / "skillchain").rglob("*.py")))
"""The package's code as it was when this process started, which is the code that runs (an
edit during a long run must not label results of the old code with the new one's hash)."""


def _evaluate(path: Path, policy: str, episodes: int, stream: int) -> dict[str, Any]:
    """``skillchain evaluate PATH --policy POLICY --episodes N --seed STREAM --json``, cached
    beside the task file under a hash of its text, of the package's code (the oracles, skills and
    scenes) and, for ``skills``, of the library's cards: a changed instance, a changed oracle or
    a retrained skill is evaluated again."""
    import hashlib

    from skillchain.seeding import Stream, seeds
    from skillchain.tasks.evaluate import evaluate_named

    text = path.read_bytes() + _CODE
    if policy == "skills":  # retrained skills invalidate the cache
        text += b"".join(c.read_bytes() for c in sorted((ROOT / "skills" / "library").glob("*/card.json")))
    digest = hashlib.sha256(text).hexdigest()[:8]
    cache = path.with_name(f"{path.stem}.{policy}.{digest}.json")
    if cache.exists():
        data: dict[str, Any] = json.loads(cache.read_text())
        if data["episodes"] == episodes:
            return data
    res = evaluate_named(path, policy, seeds(Stream.HELD_OUT, stream, episodes), progress=False)
    res.write_json(cache)
    return json.loads(cache.read_text())


def _where_it_failed(task: dict[str, Any], episode: dict[str, Any]) -> str:
    """The skill of the first subtask (in file order) not done when a failed episode ended,
    and how its first try ended (``carry: failure``): what went wrong. The retries after a
    dropped load only say that they could not start."""
    for sub in task["subtasks"]:
        if not episode["done"][sub["id"]]:
            tries = [a for a in episode["attempts"] if a["subtask"] == sub["id"]]
            how = tries[0]["outcome"] if tries else "never started"
            if tries and tries[0]["success"]:
                how = "undone later"  # it succeeded, then a later skill undid it
            return f"{sub['skill']}: {how}"
    return "none"  # (a success has every subtask done)


def main() -> None:
    """Draws, writes and evaluates the suite; writes the results."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--templates", nargs="+", default=list(TEMPLATES), choices=list(TEMPLATES))
    ap.add_argument("--instances", type=int, default=50, help="instances per template")
    ap.add_argument("--episodes", type=int, default=2, help="episodes per instance")
    ap.add_argument("--suite-seeds", type=int, nargs="+", default=[0, 1], help="suites (= seed streams)")
    ap.add_argument("--policies", nargs="+", default=["oracle", "skills"], choices=["oracle", "skills"])
    ap.add_argument("--root", type=Path, default=ROOT / "runs" / "suite")
    ap.add_argument("--shard", default="0/1", help="K/N: evaluate only instances k with k %% N == K")
    ap.add_argument(
        "--keep-other-templates",
        action="store_true",
        help="keep the results file's rows of templates, policies and suites not run now (each row dated)",
    )
    args = ap.parse_args()
    shard, shards = (int(v) for v in args.shard.split("/"))
    jobs = [
        (s, t, k, p)
        for s in args.suite_seeds
        for t in args.templates
        for k in range(args.instances)
        for p in args.policies
        if k % shards == shard
    ]
    rows: dict[tuple[int, str, str], dict[str, Any]] = {}
    with Progress() as bar:
        job = bar.add_task("task suite", total=len(jobs))
        for s, t, k, p in jobs:
            path = write_instance(t, s, k, args.root)
            data = _evaluate(path, p, args.episodes, s)
            row = rows.setdefault((s, t, p), {"episodes": 0, "successes": 0, "failures": Counter()})
            task = yaml.safe_load(path.read_text())
            for e in data["per_episode"]:
                ok = all(e["done"].values())
                row["episodes"] += 1
                row["successes"] += ok
                if not ok:
                    row["failures"][_where_it_failed(task, e)] += 1
            bar.update(job, advance=1, description=f"task suite s{s} {t} {p}")
    if shards > 1:
        print(f"shard {args.shard} done; run without --shard to write the results")
        return
    _report(rows, args)


def _report(rows: dict[tuple[int, str, str], dict[str, Any]], args: argparse.Namespace) -> None:
    """Writes the table, the failure counts, the JSON and the bar plot."""
    out: list[dict[str, Any]] = []
    for (s, t, p), r in rows.items():
        lo, hi = wilson_interval(r["successes"], r["episodes"])
        out.append(
            {
                "template": t,
                "policy": p,
                "suite_seed": s,
                "episodes": r["episodes"],
                "successes": r["successes"],
                "full_success": r["successes"] / r["episodes"],
                "ci95": [lo, hi],
                "failures": dict(r["failures"]),
            }
        )
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M")
    for row in out:
        row["measured"] = now
    if args.keep_other_templates and (RESULTS / "task_suite.json").exists():
        before = json.loads((RESULTS / "task_suite.json").read_text())
        ran = {(t, p, s) for t in args.templates for p in args.policies for s in args.suite_seeds}
        kept = [r for r in before["rows"] if (r["template"], r["policy"], r["suite_seed"]) not in ran]
        for r in kept:
            r.setdefault("measured", before["date"][:16].replace("T", " "))
        order = list(TEMPLATES)
        out = sorted(out + kept, key=lambda r: (r["suite_seed"], order.index(r["template"]), r["policy"]))
    table = [
        [r["template"], r["policy"], r["suite_seed"], _rate(r), r["episodes"], r["measured"]] for r in out
    ]
    failures = [[r["template"], r["policy"], r["suite_seed"], _top(r["failures"])] for r in out]
    text = "## Procedural task suite: graphs with no params, drawn over the workspace\n\n"
    text += md_table(
        ["template", "policy", "suite (seed stream)", "full success (95% CI)", "episodes", "measured"], table
    )
    text += (
        f"\n{args.instances} instances per template, {args.episodes} episodes each; suite seed s "
        "draws the instances and is the held-out seed stream they run on. No subtask has `params` "
        "and only the last subtask of each chain a `success`: the outcome the task is for (`on`, "
        "`inside`, `connected`). *measured*: when the row was evaluated (UTC); a run over some "
        "templates or suites keeps the other rows as they were.\n\n### Where the failed episodes stopped\n\n"
    )
    text += md_table(
        ["template", "policy", "suite", "first subtask not done: its first try (episodes)"], failures
    )
    text += "\n![success per template](task_suite.png)\n"
    _plot(out, RESULTS / "task_suite.png")
    write_results(
        "task_suite",
        {"instances": args.instances, "episodes_per_instance": args.episodes, "rows": out},
        text,
    )


def _rate(row: dict[str, Any]) -> str:
    lo, hi = row["ci95"]
    return f"{row['full_success']:.0%} ({lo:.0%}–{hi:.0%})"


def _top(failures: dict[str, int]) -> str:
    """The four commonest places failed episodes stopped."""
    return ", ".join(f"{why} ×{n}" for why, n in Counter(failures).most_common(4)) or "—"


def _plot(rows: list[dict[str, Any]], path: Path) -> None:
    """Full success per template: a bar per (policy, suite), with its 95% interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    templates = list(dict.fromkeys(r["template"] for r in rows))
    series = list(dict.fromkeys((r["policy"], r["suite_seed"]) for r in rows))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(templates)), 3.8))
    width = 0.8 / len(series)
    for j, (p, s) in enumerate(series):
        mine = {r["template"]: r for r in rows if r["policy"] == p and r["suite_seed"] == s}
        xs = [i + (j - (len(series) - 1) / 2) * width for i, t in enumerate(templates) if t in mine]
        ys = [mine[t]["full_success"] for t in templates if t in mine]
        shown = [t for t in templates if t in mine]
        # Clipped at 0: a Wilson bound at 0 or 1 can land a rounding error past the rate.
        err = [
            [max(0.0, y - mine[t]["ci95"][0]) for t, y in zip(shown, ys, strict=True)],
            [max(0.0, mine[t]["ci95"][1] - y) for t, y in zip(shown, ys, strict=True)],
        ]
        ax.bar(xs, ys, width, yerr=err, capsize=2, label=f"{p}, suite {s}")
    ax.set_xticks(range(len(templates)), templates, rotation=20)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("full-task success")
    ax.axhline(0.9, color="k", lw=0.7, ls=":")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
