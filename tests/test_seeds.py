"""The seed plan (mlpcpg.seeds): named streams spawned from the run seed."""

import numpy as np
import pytest
import torch

from mlpcpg.seeds import STREAMS, stream_generator, stream_seed


def test_streams_are_the_children_of_the_run_seeds_seed_sequence():
    for index, stream in enumerate(STREAMS):
        child = np.random.SeedSequence(7).spawn(len(STREAMS))[index]
        assert stream_seed(7, stream) == int(child.generate_state(1)[0])
    # Pinned: a change here changes every run's numbers (a new SEED_PLAN).
    assert stream_seed(0, "networks") == 3757552657 and stream_seed(1, "env") == 3734005922


def test_no_two_streams_of_the_first_hundred_runs_share_a_seed():
    seeds = [stream_seed(run, stream) for run in range(100) for stream in STREAMS]
    assert len(set(seeds)) == len(seeds)


def test_a_stream_generator_is_seeded_with_its_stream_seed():
    expected = torch.Generator().manual_seed(stream_seed(3, "cpg_start"))
    assert torch.equal(torch.rand(4, generator=stream_generator(3, "cpg_start")),
                       torch.rand(4, generator=expected))


def test_unknown_streams_are_named_with_the_allowed_ones():
    with pytest.raises(ValueError, match="unknown random stream 'replay'; allowed: networks"):
        stream_seed(0, "replay")
