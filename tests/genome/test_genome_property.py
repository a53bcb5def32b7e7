"""Property-based: random valid genomes validate, build a MuJoCo model and round-trip."""

from __future__ import annotations

import mujoco
import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tol.body import build_body, frame_of_reference
from tol.body.random import random_genome
from tol.brain.cpg import CPGNetwork
from tol.genome import validate
from tol.genome.io import genome_from_dict, genome_to_dict
from tol.sim.model import build_model

genomes = st.builds(
    lambda seed, size, p: random_genome(np.random.default_rng(seed), size,
                                        {"hinge": p, "brick": 1.0 - p}),
    st.integers(0, 2**32 - 1), st.integers(1, 25), st.floats(0.0, 1.0),
)


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(genomes)
def test_random_genomes_validate_build_and_round_trip(g):
    validate(g)
    body = build_body(g)
    sim = build_model(body)
    assert sim.model.nu == body.n_hinges
    data = mujoco.MjData(sim.model)
    mujoco.mj_step(sim.model, data, nstep=20)
    assert np.isfinite(data.qpos).all()
    back = genome_from_dict(genome_to_dict(g))
    assert nx.utils.graphs_equal(back, g)
    assert genome_to_dict(back) == genome_to_dict(g)
    info = frame_of_reference(body)
    assert info["cpg_weights"] == CPGNetwork.from_body(body).n_params
