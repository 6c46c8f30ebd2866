"""The chair and shelf parts (skillchain/sim/furniture.py): sockets that are rings, slots or ledges,
pegged panels, racks; welds that also check a panel is square to its slot; the spec errors; and
the oracle chains of tasks/chair_assembly.yaml and tasks/shelf_assembly.yaml."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from skillchain.errors import SpecError
from skillchain.graph.spec import load_task_spec
from skillchain.sim.catalogue import PEG_LENGTH, rack_half_extents
from skillchain.sim.furniture import pegged_box_pieces, rack_floor_z, rack_mjcf, table_top_pieces
from skillchain.sim.kinematic import KinematicScene
from skillchain.sim.spec import ObjectSpec, SceneSpec, SocketSpec
from skillchain.sim.world_state import Pose, WorldState
from skillchain.tasks.executor import ChainExecutor, task_actors

from .conftest import ROOT, make_state

SEAT = ObjectSpec(
    name="seat",
    type="table_top",
    size=(0.1, 0.11, 0.012),
    sockets=(
        SocketSpec(at=(-0.06, -0.07), size=(0.028,)),
        SocketSpec(at=(0.0, 0.085), shape="slot", size=(0.075, 0.015)),
        SocketSpec(at=(0.0, 0.0), shape="ledge", height=0.05),
    ),
)


def test_sockets_give_sites_on_the_face_and_a_ledge_over_it() -> None:
    assert SEAT.site_names() == ("seat/socket0", "seat/socket1", "seat/socket2")
    assert SEAT.socket_site(0) == (-0.06, -0.07, 0.012)
    assert SEAT.socket_site(2) == pytest.approx((0.0, 0.0, 0.062))
    default = ObjectSpec(name="top", type="table_top", size=(0.16, 0.12, 0.012), socket_inset=0.05)
    assert np.allclose(default.socket_offsets(), [(-0.11, -0.07), (0.11, -0.07), (0.11, 0.07), (-0.11, 0.07)])


def test_a_slot_is_four_walls_round_its_rectangle_and_a_ledge_has_none() -> None:
    pieces = table_top_pieces(SEAT)
    names = [p.name for p in pieces]
    assert names.count("slab") == 1 and sum(n.startswith("ring0_") for n in names) == 8
    walls = [p for p in pieces if p.name.startswith("slot1_")]
    assert len(walls) == 4 and not any(n.startswith(("slot2", "ring2")) for n in names)
    # The inner faces of the walls bound the slot's rectangle.
    xs = sorted(p.pos[0] + s * p.half[0] for p in walls if p.name[-2] == "x" for s in (-1, 1))
    ys = sorted(p.pos[1] + s * p.half[1] for p in walls if p.name[-2] == "y" for s in (-1, 1))
    assert xs[1] == pytest.approx(-0.075) and xs[2] == pytest.approx(0.075)
    assert ys[1] == pytest.approx(0.085 - 0.015) and ys[2] == pytest.approx(0.085 + 0.015)


def test_pegs_stick_out_of_both_x_faces_at_their_heights() -> None:
    side = ObjectSpec(name="side", type="box", size=(0.006, 0.03, 0.09), pegs=(0.08,))
    pegs = [p for p in pegged_box_pieces(side) if p.name.startswith("peg")]
    assert len(pegs) == 4
    assert {round(p.pos[2], 6) for p in pegs} == {round(-0.09 + 0.08, 6)}
    assert {round(abs(p.pos[0]) + p.half[0], 6) for p in pegs} == {round(0.006 + PEG_LENGTH, 6)}
    assert side.horizontal_radius == pytest.approx(math.hypot(0.006 + PEG_LENGTH, 0.03))


def test_a_rack_stands_a_panel_on_its_plate_between_its_walls() -> None:
    size = (0.015, 0.04, 0.012)
    hx, hy, hz = rack_half_extents(size)
    rack = ObjectSpec(name="rack", type="rack", size=size)
    assert rack.fixed and rack.half_height == pytest.approx(hz) and rack.half_extents == (hx, hy, hz)
    assert -hz < rack_floor_z(size) < 0.0


@pytest.mark.parametrize(
    ("obj", "message"),
    [
        (
            {"name": "b", "type": "box", "size": [0.02, 0.02, 0.02], "sockets": [{"at": [0, 0]}]},
            "belong to a table_top",
        ),
        ({"name": "c", "type": "cylinder", "size": [0.02, 0.05], "pegs": [0.02]}, "belong to a box"),
        ({"name": "b", "type": "box", "size": [0.02, 0.02, 0.05], "pegs": [0.2]}, "not on the box"),
        (
            {"name": "t", "type": "table_top", "size": [0.1, 0.1, 0.01], "sockets": [{"at": [0.2, 0]}]},
            "off the slab",
        ),
        (
            {
                "name": "t",
                "type": "table_top",
                "size": [0.1, 0.1, 0.01],
                "sockets": [{"at": [0, 0], "shape": "slot"}],
            },
            "takes 2 size values",
        ),
        (
            {
                "name": "t",
                "type": "table_top",
                "size": [0.1, 0.1, 0.01],
                "sockets": [{"at": [0, 0], "shape": "ledge"}],
            },
            "needs a height",
        ),
    ],
)
def test_misplaced_socket_and_peg_fields_are_spec_errors(obj: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ObjectSpec.model_validate(obj)


def test_a_connection_to_a_socket_the_top_lacks_names_the_ones_it_has(tmp_path: Path) -> None:
    text = (ROOT / "tasks" / "chair_assembly.yaml").read_text().replace("socket: 4,", "socket: 5,")
    path = tmp_path / "chair.yaml"
    path.write_text(text)
    with pytest.raises(SpecError, match=r"socket 5 does not exist \('seat' has sockets 0\.\.4\)"):
        load_task_spec(path)


def _state(part_yaw: float) -> WorldState:
    def pose(yaw: float) -> Pose:
        return Pose(pos=np.zeros(3), quat=np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]))

    return make_state(objects={"panel": pose(part_yaw), "seat": pose(0.2)})


def test_a_panel_is_square_to_its_slot_either_way_round() -> None:
    assert _state(0.2).yaw_between("panel", "seat") == pytest.approx(0.0, abs=1e-9)
    assert _state(0.2 + math.pi).yaw_between("panel", "seat") == pytest.approx(0.0, abs=1e-6)
    assert _state(0.2 + math.radians(30)).yaw_between("panel", "seat") == pytest.approx(30.0)
    assert _state(0.2 - math.radians(100)).yaw_between("panel", "seat") == pytest.approx(80.0)


def test_the_kinematic_stand_in_has_the_sockets_and_the_rack_floor() -> None:
    spec = load_task_spec(ROOT / "tasks" / "shelf_assembly.yaml")
    scene = KinematicScene(spec.scene)
    state = scene.reset(np.random.default_rng(0))
    base = state.objects["base"].pos
    assert state.sites["base/socket3"][2] == pytest.approx(base[2] + 0.012 + 0.18)
    floor = state.sites["rack0/floor"]
    side = state.objects["side0"]
    assert side.pos[2] - 0.09 == pytest.approx(floor[2], abs=2e-3)  # standing on the rack's plate


@pytest.mark.mujoco
def test_the_rack_compiles_alone() -> None:
    model = mujoco.MjModel.from_xml_string(rack_mjcf((0.015, 0.04, 0.012), (0.3, 0.3, 0.3, 1.0)))
    assert model.ngeom == 5 and model.nsite >= 1


def _weld_scene() -> SceneSpec:
    """A seat with a slot, and a panel standing in front of it."""
    return SceneSpec.model_validate(
        {
            "sim_timestep": 0.005,
            "control_freq": 20,
            "objects": [
                {
                    "name": "seat",
                    "type": "table_top",
                    "size": [0.1, 0.11, 0.012],
                    "density": 800.0,
                    "sockets": [{"at": [0.0, 0.085], "shape": "slot", "size": [0.075, 0.015]}],
                    "placement": {"x": [0.0, 0.0], "y": [0.0, 0.0]},
                },
                {
                    "name": "back",
                    "type": "box",
                    "size": [0.05, 0.006, 0.07],
                    "placement": {"x": [0.0, 0.0], "y": [-0.28, -0.28]},
                },
            ],
            "connections": [
                {"part": "back", "to": "seat", "socket": 0, "min_cos": 0.94, "max_yaw_deg": 10.0}
            ],
        }
    )


@pytest.mark.mujoco
@pytest.mark.parametrize(("yaw_deg", "welded"), [(0.0, True), (180.0, True), (30.0, False)])
def test_a_panel_is_welded_into_its_slot_only_square_to_it(yaw_deg: float, welded: bool) -> None:
    from skillchain.sim.scene import Scene

    scene = Scene(_weld_scene())
    try:
        state = scene.reset(np.random.default_rng(0))
        slot = state.sites["seat/socket0"]
        # Stand the panel 5 mm over the slot's floor (the slab's face), turned, and let it drop.
        yaw = math.radians(yaw_deg)
        pos = slot + np.array([0.0, 0.0, 0.07 + 0.005])
        quat = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        scene.env.sim.data.set_joint_qpos(scene._object_joint["back"], np.concatenate([pos, quat]))
        scene.env.sim.forward()
        for _ in range(10):
            state = scene.step(np.zeros(scene.action_dim))
        assert (frozenset(("back", "seat")) in state.connections) is welded
    finally:
        scene.close()


@pytest.mark.mujoco
@pytest.mark.parametrize("task", ["chair_assembly", "shelf_assembly"])
def test_the_oracle_chain_assembles_the_furniture(task: str) -> None:
    spec = load_task_spec(ROOT / "tasks" / f"{task}.yaml")
    ex = ChainExecutor(spec, task_actors(spec, "oracle")[0])
    try:
        for seed in (1, 2):
            ep = ex.run(seed=seed)
            assert ep.completed == len(spec.subtasks), (seed, [a for a in ep.attempts if not a.success])
            made = ex.scene.state.connections
            assert all(frozenset((c.part, c.to)) in made for c in spec.scene.connections)
    finally:
        ex.close()


@pytest.mark.parametrize("task", ["chair_assembly", "shelf_assembly"])
def test_the_goal_variant_is_the_same_scene_with_no_order_and_its_recorded_order_is_the_twins(
    task: str,
) -> None:
    from skillchain.curricula.recorded import recorded_order
    from skillchain.curricula.spec import BackwardSpec, load_curriculum_spec
    from skillchain.paths import repo_path

    ordered = load_task_spec(ROOT / "tasks" / f"{task}.yaml")
    goal = load_task_spec(ROOT / "tasks" / f"{task}_goal.yaml")
    assert goal.scene == ordered.scene
    assert [s.id for s in goal.subtasks] != [s.id for s in ordered.subtasks]  # listed shuffled
    assert {s.id for s in goal.subtasks} == {s.id for s in ordered.subtasks}
    assert all(not s.after for s in goal.subtasks) and goal.goal is not None
    # The goal is every connection of the scene; a carry waits for its part to be lifted.
    assert len(goal.goal.of) == len(goal.scene.connections)  # type: ignore[union-attr]
    assert all(s.requires is not None for s in goal.subtasks if s.id.startswith("carry_"))
    curriculum = load_curriculum_spec(ROOT / "curricula" / f"backward_{task}_goal.yaml")
    assert isinstance(curriculum, BackwardSpec) and curriculum.order_from is not None
    order = recorded_order(repo_path(curriculum.order_from), 0.8, [s.id for s in goal.subtasks])
    position = {sid: i for i, sid in enumerate(order)}
    assert sorted(order) == sorted(position)  # each subtask once
    for s in ordered.subtasks:  # the recorded successes keep the twin's order
        assert all(position[a] < position[s.id] for a in s.after), s.id
