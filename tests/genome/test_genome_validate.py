"""Every validation rule refuses with a message naming the module and the rule."""

from __future__ import annotations

import networkx as nx
import pytest

from tol.genome import GenomeError, add_module, new_genome, validate
from tol.genome.io import genome_from_dict, genome_to_dict


def leg() -> nx.DiGraph:
    g = new_genome("leg")
    add_module(g, "core", 1, "h", "hinge")
    add_module(g, "h", 1, "b", "brick")
    return g


def test_a_valid_genome_passes():
    assert validate(leg()) is not None


def test_empty_genome():
    with pytest.raises(GenomeError, match="empty"):
        validate(nx.DiGraph())


def test_unknown_module_type_names_the_module():
    g = leg()
    g.nodes["b"]["type"] = "wheel"
    with pytest.raises(GenomeError, match=r"module 'b': unknown type 'wheel'"):
        validate(g)


@pytest.mark.parametrize("orientation", [45, -90, 360, "90", 90.0, True])
def test_orientation_must_be_a_quarter_turn(orientation):
    g = leg()
    g.nodes["h"]["orientation"] = orientation
    with pytest.raises(GenomeError, match=r"module 'h': orientation"):
        validate(g)


@pytest.mark.parametrize("color", ["red", [1, 0], [0.1, 0.2, 2.0], [0.1, float("nan"), 0.3],
                                   [True, 0, 0], {"r": 1}])
def test_color_is_three_numbers_from_0_to_1(color):
    g = leg()
    g.nodes["b"]["color"] = color
    with pytest.raises(GenomeError, match=r"module 'b': color"):
        validate(g)
    g.nodes["b"]["color"] = [0.04, 0.26, 0.72]
    assert validate(g) is g


def test_no_core():
    g = nx.DiGraph()
    g.add_node("b", type="brick", orientation=0)
    with pytest.raises(GenomeError, match="no core"):
        validate(g)


def test_exactly_one_core():
    g = leg()
    add_module(g, "core", 2, "core2", "core")
    with pytest.raises(GenomeError, match="2 cores"):
        validate(g)


def test_core_must_be_root():
    g = nx.DiGraph()
    g.add_node("b", type="brick", orientation=0)
    g.add_node("core", type="core", orientation=0)
    g.add_edge("b", "core", slot=1)
    with pytest.raises(GenomeError, match=r"module 'core': the core must be the root"):
        validate(g)


def test_one_parent_each():
    g = leg()
    add_module(g, "core", 2, "h2", "hinge")
    g.add_edge("h2", "b", slot=1)
    with pytest.raises(GenomeError, match=r"module 'b' has 2 parents"):
        validate(g)


def test_no_cycles():
    g = leg()
    g.add_node("x", type="brick", orientation=0)
    g.add_node("y", type="brick", orientation=0)
    g.add_edge("x", "y", slot=1)
    g.add_edge("y", "x", slot=1)
    with pytest.raises(GenomeError, match="cycle"):
        validate(g)


def test_connected_to_the_core():
    g = leg()
    g.add_node("lost", type="brick", orientation=0)
    with pytest.raises(GenomeError, match=r"module 'lost' is not connected to the core"):
        validate(g)


@pytest.mark.parametrize(("parent", "slot"), [("h", 0), ("h", 2), ("b", 0), ("core", 4),
                                              ("core", "1")])
def test_slots_valid_for_the_module_type(parent, slot):
    g = leg()
    g.add_node("new", type="brick", orientation=0)
    g.add_edge(parent, "new", slot=slot)
    with pytest.raises(GenomeError, match=r"module 'new': slot .* is not a child slot"):
        validate(g)


def test_slot_used_once():
    g = leg()
    add_module(g, "core", 2, "x", "brick")
    g.add_node("y", type="brick", orientation=0)
    g.add_edge("core", "y", slot=2)
    with pytest.raises(GenomeError, match=r"module 'core': slot 2 is used by both"):
        validate(g)


def test_no_two_modules_in_one_grid_cell():
    # core -> brick (0, 1) -> left brick (-1, 1) -> left brick (-1, 0) -> left (0, 0): core's
    g = new_genome()
    add_module(g, "core", 1, "a", "brick")
    add_module(g, "a", 2, "b", "brick")
    add_module(g, "b", 2, "c", "brick")
    add_module(g, "c", 2, "d", "brick")
    with pytest.raises(GenomeError, match=r"modules 'core' and 'd' occupy the same grid cell"):
        validate(g)


def test_rolled_modules_leave_the_plane_without_collisions():
    # a brick rolled 90 degrees has its left slot pointing up: (0, 1) -> (0, 1, 1)
    g = new_genome()
    add_module(g, "core", 1, "a", "brick", orientation=90)
    add_module(g, "a", 2, "up", "brick")
    validate(g)
    from tol.genome.lattice import lattice

    assert lattice(g)["up"].pos == (0, 1, 1)


def test_maximum_size_is_configurable():
    g = leg()
    validate(g, max_modules=3)
    with pytest.raises(GenomeError, match="3 modules, more than the maximum of 2"):
        validate(g, max_modules=2)


def test_core_orientation_and_camera_slot():
    g = leg()
    g.nodes["core"]["orientation"] = 90
    with pytest.raises(GenomeError, match="core's orientation must be 0"):
        validate(g)
    g = leg()
    g.nodes["core"]["camera_slot"] = 7
    with pytest.raises(GenomeError, match="camera_slot"):
        validate(g)


def test_json_round_trip_keeps_metadata():
    g = leg()
    g.nodes["b"]["color"] = [0.1, 0.2, 0.3]
    back = genome_from_dict(genome_to_dict(g))
    assert genome_to_dict(back) == genome_to_dict(g)
    assert nx.utils.graphs_equal(back, g)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(format="other"), "not a tol genome"),
        (lambda d: d.update(version=99), "version 99 is not supported"),
        (lambda d: d.update(modules="x"), "needs a 'modules' list"),
        (lambda d: d["connections"].append({"parent": "core", "child": "zz", "slot": 2}),
         "unknown child module 'zz'"),
        (lambda d: d["modules"].append(dict(d["modules"][0])), "appears twice"),
    ],
)
def test_malformed_json_is_refused(change, message):
    d = genome_to_dict(leg())
    change(d)
    with pytest.raises(GenomeError, match=message):
        genome_from_dict(d)
