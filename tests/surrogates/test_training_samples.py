"""Which stored runs the GCNN trains on (surrogates.gcnn.training.load_training_samples)."""

import numpy as np
import pytest

from aero_opt.cfd.store import Sample, SampleStore
from aero_opt.errors import ConfigError
from surrogates.gcnn.training import load_training_samples


def _sample(key, status="converged", template="coarse", n=6):
    return Sample(key=key, spec=key, source="t", status=status, conditions={"mach": 0.85, "alpha": 0.0},
                  template=template, cd=0.05, cl=0.0, surface=np.zeros((n, 2)), cp=np.zeros(n), p=np.zeros(n))  # fmt: skip


def test_limit_cycles_and_capped_runs_are_left_out_unless_asked(tmp_path):
    db = tmp_path / "d.sqlite"
    with SampleStore(db) as st:
        for i in range(6):
            st.put(_sample(f"c{i}"))
        st.put(_sample("osc", "oscillating"))
        st.put(_sample("cap", "max_iter"))
        st.put(_sample("bad", "failed"))
    assert {s.key for s in load_training_samples(db)} == {f"c{i}" for i in range(6)}
    assert {s.key for s in load_training_samples(db, oscillating=True)} == {f"c{i}" for i in range(6)} | {"osc"}


def test_samples_of_two_templates_are_refused(tmp_path):
    db = tmp_path / "d.sqlite"
    with SampleStore(db) as st:
        for i in range(6):
            st.put(_sample(f"c{i}", template="coarse" if i % 2 else "coarse-r20"))
    with pytest.raises(ConfigError, match=r"several CFD templates \['coarse', 'coarse-r20'\]"):
        load_training_samples(db)
