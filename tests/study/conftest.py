"""The study tests encode the same few airfoils over and over (every ``run_study`` encodes its initial
airfoil: 800 Adam steps, about 10 s a call, two thirds of a short study's test). Within one test session an
encoding is computed once and then taken from memory, keyed by everything it depends on: the model's
weights and template, the points and the settings. Encoding itself is tested in tests/representation."""

from __future__ import annotations

import copy
import hashlib

import numpy as np
import pytest


def _model_digest(model) -> str:
    h = hashlib.sha256()
    for name, value in sorted(model.net.state_dict().items()):
        h.update(name.encode())
        h.update(value.detach().cpu().numpy().tobytes())
    if model.codes is not None:
        h.update(model.codes.detach().cpu().numpy().tobytes())
    h.update(np.ascontiguousarray(model.template.vertices).tobytes())
    return h.hexdigest()


@pytest.fixture(autouse=True, scope="session")
def encode_once_per_session():
    from aero_opt.representation.autodecoder import AutoDecoder, EncodeSettings

    real = AutoDecoder.encode
    memo: dict[tuple, object] = {}
    digests: dict[int, tuple[object, str]] = {}

    def encode(self, points, settings=None, progress=None):
        held = digests.get(id(self))
        if held is None or held[0] is not self:
            held = digests[id(self)] = (self, _model_digest(self))
        settings = settings or EncodeSettings()
        key = (held[1], np.asarray(points, dtype=float).tobytes(), repr(settings), str(self.device))
        if key not in memo:
            memo[key] = real(self, points, settings, progress)
        return copy.deepcopy(memo[key])  # its tensors too: a caller may change them in place

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(AutoDecoder, "encode", encode)
        yield
