"""The Revolve importer: the seed robots import, invalid files are refused with a reason."""

from __future__ import annotations

import networkx as nx
import pytest

from tests.conftest import SEED_YAML, SEEDS
from tol.genome import GenomeError
from tol.genome.io import genome_to_dict, load_genome
from tol.genome.lattice import lattice
from tol.genome.revolve import genome_from_revolve_text


@pytest.mark.parametrize("name", SEEDS)
def test_seed_files_import_and_match_genomes_dir(name, seed_genomes):
    g = load_genome(SEED_YAML / f"{name}.yaml")
    assert genome_to_dict(g) == genome_to_dict(seed_genomes[name])


def test_types_orientations_and_colours(seed_genomes):
    g = seed_genomes["spider9"]
    assert g.nodes["Core"]["type"] == "core"
    assert g.nodes["Leg00Joint"] == {"type": "hinge", "orientation": 90,
                                     "color": [0.98, 0.98, 0.98]}
    assert g.nodes["Leg00"]["orientation"] == 270  # -90 normalised
    assert g.edges["Core", "Leg00Joint"]["slot"] == 0


def doc(children: str, core_type: str = "Core") -> str:
    return f"""
body:
  id: C
  type: {core_type}
  children:
{children}
"""


def test_core_component_and_string_slot_keys():
    g = genome_from_revolve_text(doc('    "2":\n      id: H\n      type: ActiveHinge\n',
                                     "CoreComponent"))
    assert g.edges["C", "H"]["slot"] == 2


def test_brick_attached_by_another_slot_renames_its_children():
    # A brick hanging from its own slot 2 (its left face): its slot 0 faces the parent's right.
    text = doc("""    1:
      id: B
      type: FixedBrick
      slot: 2
      children:
        0:
          id: X
          type: FixedBrick
        3:
          id: Y
          type: FixedBrick
""")
    g = genome_from_revolve_text(text)
    assert g.edges["B", "X"]["slot"] == 3
    assert g.edges["B", "Y"]["slot"] == 1
    cells = lattice(g)
    assert cells["Y"].pos == (0, 2, 0)
    assert cells["X"].pos == (1, 1, 0)


def test_hinge_attached_by_its_servo_is_kept_reversed():
    text = doc("""    1:
      id: H
      type: ActiveHinge
      slot: 1
      children:
        0:
          id: B
          type: FixedBrick
""")
    g = genome_from_revolve_text(text)
    assert g.nodes["H"]["reversed"] is True
    assert g.edges["H", "B"]["slot"] == 1


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("body: [1, 2", "not valid YAML"),
        ("- a\n- b\n", "must hold a mapping"),
        ("id: x\n", "needs a 'body'"),
        (doc("    1:\n      id: T\n      type: TouchSensor\n"),
         "module 'T': Revolve type 'TouchSensor' is not supported"),
        (doc("    1:\n      id: H\n      type: ActiveHinge\n      orientation: 45\n"),
         "module 'H': orientation 45 is not a multiple of 90"),
        (doc("    7:\n      id: H\n      type: ActiveHinge\n"), "child slot 7 is not a slot"),
        (doc("    1:\n      id: C\n      type: FixedBrick\n"), "id used twice"),
        (doc("    1:\n      id: H\n      type: ActiveHinge\n      children:\n"
             "        2:\n          id: B\n          type: FixedBrick\n"),
         "module 'H': a child at slot 2 is not possible"),
        (doc("    1:\n      id: B\n      type: FixedBrick\n      children:\n"
             "        0:\n          id: X\n          type: FixedBrick\n"),
         "module 'B': a child at slot 0 is not possible"),
        ("body:\n  id: B\n  type: FixedBrick\n", "root of a Revolve body must be a core"),
        (doc("    1:\n      id: K\n      type: Core\n"), "genome has 2 cores|cannot hang"),
        (doc("    1: 5\n"), "must be a mapping"),
        (doc("    1:\n      type: FixedBrick\n"), "needs an 'id'"),
        ("!!python/object/apply:os.system ['echo hi']", "not valid YAML"),
    ],
)
def test_invalid_files_are_refused_with_a_reason(text, message):
    with pytest.raises(GenomeError, match=message):
        genome_from_revolve_text(text)


def test_grid_collision_in_a_revolve_file_is_refused():
    text = doc("""    1:
      id: A
      type: FixedBrick
      children:
        2:
          id: B
          type: FixedBrick
          children:
            2:
              id: D
              type: FixedBrick
              children:
                2:
                  id: E
                  type: FixedBrick
""")
    with pytest.raises(GenomeError, match="occupy the same grid cell"):
        genome_from_revolve_text(text)


def test_importer_returns_a_networkx_tree(seed_genomes):
    for g in seed_genomes.values():
        assert nx.is_arborescence(g)
